#version 3.7;
global_settings { assumed_gamma 1.0 }
camera { location <0, 1, -5> look_at 0 }
light_source { <10, 10, -10> color rgb 1 }
background { color rgb <0.1, 0.2, 0.3> }
sphere { <clock, 0, 0>, 1 pigment { rgb 1 } }
box { -1, 1 pigment { rgb <1, 0, 0> } }
cylinder { 0, y, 0.5 rotate y*360*clock_delta }
torus { 1, 0.1 translate x*frame_number }
