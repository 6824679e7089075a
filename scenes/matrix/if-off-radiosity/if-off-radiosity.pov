// pipov stability matrix, case if-off-radiosity: radiosity behind #if (Use_Rad), with
// #declare Use_Rad = off: the branch never runs, the scene is window-invariant and incremental.
#version 3.7;
#declare Use_Rad = off;
global_settings {
  assumed_gamma 1.0
  #if (Use_Rad)
    radiosity { count 20 error_bound 1.8 recursion_limit 1 nearest_count 3 }
  #end
}
camera { location <0, 2.5, -6> look_at <0, 0.8, 0> angle 50 }
light_source { <-5, 8, -6> color rgb 1 }
background { color rgb <0.6, 0.7, 0.9> }
plane { y, 0 pigment { checker color rgb 0.85 color rgb <0.2, 0.3, 0.4> } finish { diffuse 0.8 } }
sphere { <-1.2, 0.8, 0.8>, 0.8 pigment { color rgb <0.8, 0.2, 0.1> } finish { phong 0.5 } }
sphere { <-2 + 4 * clock, 0.5, -0.5>, 0.5 pigment { color rgb <0.2, 0.5, 0.9> } finish { phong 0.6 } }
