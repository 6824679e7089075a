// pipov stability matrix, case photons: Photon-mapped caustics from a glass ball, with a moving ball.
#version 3.7;
global_settings { assumed_gamma 1.0 photons { count 400 } }
camera { location <0, 2.5, -6> look_at <0, 0.8, 0> angle 50 }
light_source { <-5, 8, -6> color rgb 1 photons { refraction on reflection off } }
background { color rgb <0.6, 0.7, 0.9> }
plane { y, 0 pigment { checker color rgb 0.85 color rgb <0.2, 0.3, 0.4> } finish { diffuse 0.8 } }

sphere { <-1.0, 0.8, 0.6>, 0.8 pigment { color rgbf <1, 1, 1, 0.9> } finish { specular 0.6 }
  interior { ior 1.5 } photons { target refraction on reflection off } }
sphere { <-2 + 4 * clock, 0.5, -0.5>, 0.5 pigment { color rgb <0.2, 0.5, 0.9> } finish { phong 0.6 } }
