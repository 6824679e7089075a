// Writes one line per frame: the writes must happen once per frame, in order.
#version 3.7;
#if (frame_number = 1)
  #fopen Log "writer-log.txt" write
#else
  #fopen Log "writer-log.txt" append
#end
#write (Log, "frame ", str(frame_number, 0, 0), " clock ", str(clock, 0, 4), "\n")
#fclose Log
camera { location <0, 0, -4> look_at 0 }
light_source { <3, 3, -3> color rgb 1 }
sphere { <clock, 0, 0>, 1 pigment { color rgb <1, 0.5, 0> } }
