// pipov feature scene: rand() with a seed, at parse time
#version 3.7;
global_settings { assumed_gamma 1.0 }
camera { location <0, 1.5, -4> look_at <0, 0.6, 0> angle 50 }
light_source { <-4, 6, -5> color rgb 1 }
background { color rgb <0.5, 0.6, 0.8> }
plane { y, 0 pigment { checker color rgb 0.9 color rgb 0.2 } }
#declare R = seed(7); #declare I = 0; #while (I < 8) sphere { <rand(R)*3-1.5, rand(R), rand(R)*2>, 0.2 pigment { rgb <rand(R), rand(R), rand(R)> } } #declare I = I + 1; #end
