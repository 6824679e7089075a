// pipov stability matrix, case guarded-fopen-off: a macro that writes a file only when given a
// name, called every frame with "": POV-Ray, asked, never reaches the #fopen, so the frames
// need not render in order.
#version 3.7;
global_settings { assumed_gamma 1.0 }
#include "log.inc"
Log_Frame("", concat("// frame ", str(frame_number, 0, 0)))
camera { location <0, 2.5, -6> look_at <0, 0.8, 0> angle 50 }
light_source { <-5, 8, -6> color rgb 1 }
background { color rgb <0.6, 0.7, 0.9> }
plane { y, 0 pigment { checker color rgb 0.85 color rgb <0.2, 0.3, 0.4> } finish { diffuse 0.8 } }
sphere { <-1.2, 0.8, 0.8>, 0.8 pigment { color rgb <0.8, 0.2, 0.1> } finish { phong 0.5 } }
sphere { <-2 + 4 * clock, 0.5, -0.5>, 0.5 pigment { color rgb <0.2, 0.5, 0.9> } finish { phong 0.6 } }
