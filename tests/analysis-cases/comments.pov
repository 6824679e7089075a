// clock frame_number
/* clock /* nested clock */ still a comment: clock */
#debug "clock"
sphere { 0, 1 } // moves with clock? no.
text { ttf "timrom.ttf" "clock = frame_number" 0.1, 0 }
box { -1, 1 /* clock */ }
