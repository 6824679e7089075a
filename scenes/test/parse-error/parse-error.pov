// Frames 1, 2 and 4 parse; frame 3 has a parse error.
#version 3.7;
camera { location <0, 0, -4> look_at 0 }
light_source { <3, 3, -3> color rgb 1 }
#if (frame_number = 3)
  sphere { 0, 1 pigment { colr rgb 1 } }
#end
sphere { <clock, 0, 0>, 1 pigment { color rgb <0, 0.5, 1> } }
