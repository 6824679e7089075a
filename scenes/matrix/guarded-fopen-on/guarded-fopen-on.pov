// pipov stability matrix, case guarded-fopen-on: the macro of guarded-fopen-off, given a file
// name from frame 3 on: POV-Ray, asked, reaches the #fopen in frames 3-5, so the frames render
// in order in one run and frames.log is written as stock writes it.
#version 3.7;
global_settings { assumed_gamma 1.0 }
#include "log.inc"
#if (clock > 0.4)
  #declare Log_Name = "frames.log";
#else
  #declare Log_Name = "";
#end
Log_Frame(Log_Name, concat("// frame ", str(frame_number, 0, 0)))
camera { location <0, 2.5, -6> look_at <0, 0.8, 0> angle 50 }
light_source { <-5, 8, -6> color rgb 1 }
background { color rgb <0.6, 0.7, 0.9> }
plane { y, 0 pigment { checker color rgb 0.85 color rgb <0.2, 0.3, 0.4> } finish { diffuse 0.8 } }
sphere { <-1.2, 0.8, 0.8>, 0.8 pigment { color rgb <0.8, 0.2, 0.1> } finish { phong 0.5 } }
sphere { <-2 + 4 * clock, 0.5, -0.5>, 0.5 pigment { color rgb <0.2, 0.5, 0.9> } finish { phong 0.6 } }
