// A still for single-image mode: reflections, a transparent ball, fine checker detail.
#version 3.7;
global_settings { assumed_gamma 1.0 }
camera { location <0, 2.5, -6> look_at <0, 0.6, 0> }
light_source { <-5, 8, -5> color rgb 1 }
light_source { <6, 4, -3> color rgb 0.4 }
plane { y, 0 pigment { checker color rgb 1 color rgb <0.2, 0.3, 0.4> scale 0.5 } finish { reflection 0.15 } }
sphere { <-1, 1, 1>, 1 pigment { color rgb 0.9 } finish { reflection 0.6 } }
sphere { <1.2, 0.7, 0>, 0.7 pigment { color rgbf <0.9, 1, 0.9, 0.8> } finish { phong 0.9 } interior { ior 1.5 } }
box { <-0.4, 0, -0.4>, <0.4, 0.8, 0.4> rotate y * 30 translate <0.3, 0, -1.5> pigment { color rgb <0.9, 0.4, 0.2> } }
