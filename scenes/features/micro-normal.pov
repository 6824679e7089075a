// pipov feature scene: normal with a pattern, averaged
#version 3.7;
global_settings { assumed_gamma 1.0 }
camera { location <0, 1.5, -4> look_at <0, 0.6, 0> angle 50 }
light_source { <-4, 6, -5> color rgb 1 }
background { color rgb <0.5, 0.6, 0.8> }
plane { y, 0 pigment { checker color rgb 0.9 color rgb 0.2 } }
sphere { <0, 0.8, 0>, 0.8 pigment { rgb <0.8, 0.3, 0.2> } normal { average normal_map { [1 bumps 0.5 scale 0.1] [1 wrinkles 0.5 scale 0.1] } } finish { reflection 0.3 } }
