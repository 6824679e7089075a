// Small test animation: moving spheres over a checkered plane, a mirror ball, #debug text.
#version 3.7;
global_settings { assumed_gamma 1.0 }
#debug concat("orbit frame ", str(frame_number, 0, 0), " clock ", str(clock, 0, 3), "\n")
camera { location <0, 2, -6> look_at <0, 0.5, 0> }
light_source { <-5, 8, -5> color rgb 1 }
plane { y, 0 pigment { checker color rgb 1 color rgb <0.2, 0.3, 0.4> } finish { reflection 0.1 } }
sphere { <0, 1, 1>, 1 pigment { color rgb 0.9 } finish { reflection 0.5 } }
sphere { <2 * cos(2 * pi * clock), 0.4, 2 * sin(2 * pi * clock)>, 0.4 pigment { color rgb <1, 0.3, 0.2> } }
box { <-0.3, 0, -0.3>, <0.3, 0.6, 0.3> rotate y * 360 * clock translate <-2, 0, -0.5> pigment { color rgb <0.2, 0.8, 0.3> } }
