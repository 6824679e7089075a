// pipov stability matrix, case fisheye-direct: The scene of direct-only under a fisheye camera, which pipov does not model: `--marks boxes` marks as `silhouette` instead, and says so.
#version 3.7;
global_settings { assumed_gamma 1.0 }
camera { fisheye location <0, 2.5, -6> look_at <0, 0.8, 0> angle 120 }
light_source { <-5, 8, -6> color rgb 1 }
background { color rgb <0.6, 0.7, 0.9> }
plane { y, 0 pigment { checker color rgb 0.85 color rgb <0.2, 0.3, 0.4> } finish { diffuse 0.8 } }
sphere { <-1.2, 0.8, 0.8>, 0.8 pigment { color rgb <0.8, 0.2, 0.1> } finish { diffuse 0.7 } }
sphere { <-2 + 4 * clock, 0.5, -0.5>, 0.5 pigment { color rgb <0.2, 0.5, 0.9> } finish { phong 0.6 reflection 0.3 } no_shadow }
