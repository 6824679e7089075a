// pipov stability matrix, case glass-only: A small ball moving behind a large static glass ball, seen only through the glass.
#version 3.7;
global_settings { assumed_gamma 1.0 }
global_settings { max_trace_level 8 }
camera { location <0, 2.5, -6> look_at <0, 0.8, 0> angle 50 }
light_source { <-5, 8, -6> color rgb 1 }
background { color rgb <0.6, 0.7, 0.9> }
plane { y, 0 pigment { checker color rgb 0.85 color rgb <0.2, 0.3, 0.4> } finish { diffuse 0.8 } }

// The static glass ball covers the whole path of the dynamic ball as seen from the camera.
sphere { <0, 1.2, 0>, 1.2
  pigment { color rgbf <1, 1, 1, 0.95> } finish { ambient 0 diffuse 0 specular 0.6 reflection 0.05 }
  interior { ior 1.5 } }
// The dynamic ball: directly behind the glass ball, moving a little from left to right.
sphere { <-0.25 + 0.5 * clock, 1.1, 2.6>, 0.2 pigment { color rgb <0.9, 0.8, 0.1> } finish { phong 0.5 } }
