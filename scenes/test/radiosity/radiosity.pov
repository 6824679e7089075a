// Radiosity: stock POV-Ray is only repeatable with +WT1 here; pipov renders whole frames.
#version 3.7;
global_settings { assumed_gamma 1.0 radiosity { count 30 recursion_limit 1 } }
camera { location <0, 1.5, -4> look_at <0, 0.5, 0> }
light_source { <2, 4, -3> color rgb 1 }
plane { y, 0 pigment { color rgb 0.8 } }
plane { z, 2 pigment { color rgb <0.9, 0.4, 0.3> } }
sphere { <clock - 0.5, 0.5, 0>, 0.5 pigment { color rgb <0.3, 0.6, 0.9> } }
