// pipov stability matrix, case far-shadow-area: Like far-shadow-point with a 3x3 area light (no randomness: a repeatable soft shadow).
#version 3.7;
global_settings { assumed_gamma 1.0 }
camera { location <0, 2.5, -6> look_at <0, 0.8, 0> angle 50 }
light_source { <-10, 6, -2> color rgb 1 area_light <0, 0, 0.4>, <0, 0.4, 0>, 3, 3 }
light_source { <3, 6, -8> color rgb 0.3 shadowless }
background { color rgb <0.6, 0.7, 0.9> }
plane { y, 0 pigment { checker color rgb 0.85 color rgb <0.2, 0.3, 0.4> } finish { diffuse 0.8 } }
sphere { <-1.2, 0.8, 0.8>, 0.8 pigment { color rgb <0.8, 0.2, 0.1> } finish { phong 0.5 } }

// The dynamic ball is far to the left and high up, outside the view, close to the light:
// its soft (five times enlarged) shadow falls on the floor in the middle of the view, 8 units away.
sphere { <-8, 4.8, -2.2 + 0.4 * clock>, 0.4 pigment { color rgb <0.2, 0.5, 0.9> } }
