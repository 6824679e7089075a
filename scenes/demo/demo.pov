// pipov demo: a fixed camera over a checkered floor; two balls stand still while three
// smaller ones orbit them (after the paper's "Balls" animation).
#version 3.7;
global_settings { assumed_gamma 1.0 }

camera { location <0, 3.2, -7.5> look_at <0, 0.6, 0> angle 50 }
light_source { <-6, 9, -6> color rgb 1 area_light <1.5, 0, 0>, <0, 0, 1.5>, 4, 4 adaptive 1 }
light_source { <5, 6, -8> color rgb 0.35 shadowless }
background { color rgb <0.55, 0.65, 0.85> }

plane { y, 0
  pigment { checker color rgb <0.9, 0.9, 0.85> color rgb <0.25, 0.3, 0.35> scale 1.2 }
  finish { diffuse 0.8 reflection 0.12 }
}

// The two balls that stay put.
sphere { <-1.1, 1, 0.6>, 1
  pigment { color rgb <0.8, 0.15, 0.1> } finish { phong 0.6 reflection 0.15 } }
sphere { <1.3, 0.8, 0.9>, 0.8
  pigment { color rgb 0.95 } finish { reflection 0.6 phong 0.9 } }

// Three balls rolling around them.
#declare N = 3;
#declare I = 0;
#while (I < N)
  #declare A = 2 * pi * (clock + I / N);
  sphere { <3.0 * cos(A), 0.45, 2.2 * sin(A) + 0.7>, 0.45
    pigment { color rgb <0.2 + 0.3 * I, 0.5, 0.9 - 0.3 * I> }
    finish { phong 0.7 reflection 0.1 }
  }
  #declare I = I + 1;
#end
