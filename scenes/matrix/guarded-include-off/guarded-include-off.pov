// pipov stability matrix, case guarded-include-off: strings.inc's Parse_String (it writes
// parse_string.tmp and includes it, an include pipov cannot follow) is called only in a branch
// that never runs (the clock never exceeds 1): POV-Ray, asked, reaches neither its #fopen nor
// its #include, so the frames get windows.
#version 3.7;
global_settings { assumed_gamma 1.0 }
#include "strings.inc"
#declare Size = 0.5;
#if (clock > 2)
  Parse_String("#declare Size = 0.7;")
#end
camera { location <0, 2.5, -6> look_at <0, 0.8, 0> angle 50 }
light_source { <-5, 8, -6> color rgb 1 }
background { color rgb <0.6, 0.7, 0.9> }
plane { y, 0 pigment { checker color rgb 0.85 color rgb <0.2, 0.3, 0.4> } finish { diffuse 0.8 } }
sphere { <-1.2, 0.8, 0.8>, 0.8 pigment { color rgb <0.8, 0.2, 0.1> } finish { phong 0.5 } }
sphere { <-2 + 4 * clock, Size, -0.5>, Size pigment { color rgb <0.2, 0.5, 0.9> } finish { phong 0.6 } }
