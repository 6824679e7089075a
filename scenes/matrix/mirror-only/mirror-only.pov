// pipov stability matrix, case mirror-only: A ball moving behind the camera, outside its view, seen only in a static mirror.
#version 3.7;
global_settings { assumed_gamma 1.0 }
camera { location <0, 2.5, -6> look_at <0, 0.8, 0> angle 50 }
light_source { <-5, 8, -6> color rgb 1 }
background { color rgb <0.6, 0.7, 0.9> }
plane { y, 0 pigment { checker color rgb 0.85 color rgb <0.2, 0.3, 0.4> } finish { diffuse 0.8 } }
sphere { <-1.2, 0.8, 0.8>, 0.8 pigment { color rgb <0.8, 0.2, 0.1> } finish { phong 0.5 } }

// The static mirror: a bounded box facing the camera.
box { <-2.2, 0.1, 1.8>, <2.2, 2.6, 1.9> pigment { color rgb 0 } finish { diffuse 0 reflection 1 } }
// The dynamic ball is behind the camera (z < -6): never in direct view, only in the mirror.
sphere { <-1.5 + 3 * clock, 0.6, -8>, 0.6 pigment { color rgb <0.1, 0.8, 0.2> } finish { phong 0.6 } }
