// Bounce: a small ball bounces in place on the left of a partition; on its right, a still life
// that is expensive to trace (glass and metal under an area light) and does not change. The
// case incremental rendering is for: the moving part is small and cheap, the static part large
// and costly. The partition is seen edge-on, tall and long enough that no straight ray from
// the right (reflected, refracted, or towards the light high above) reaches the ball.
// Motion: the ball's height is a bounce (|sin|) of the clock; it squashes a little when it
// touches the floor.
#version 3.7;
global_settings { assumed_gamma 1.0 max_trace_level 6 }

camera { location <0, 2.6, -7.5> look_at <0, 1.0, 0> angle 46 }
light_source { <0, 12, -6> color rgb 1.0 area_light <1.6, 0, 0>, <0, 0, 1.6>, 5, 5 adaptive 1 }
light_source { <6, 5, -8> color rgb 0.3 shadowless }
background { color rgb <0.5, 0.55, 0.65> }

// Floor and back wall.
plane { y, 0
  pigment { wood turbulence 0.3 color_map { [0 color rgb <0.55, 0.35, 0.18>] [1 color rgb <0.35, 0.2, 0.1>] }
            scale <0.4, 0.4, 3> rotate <0, 80, 0> }
  finish { diffuse 0.8 specular 0.2 }
}
plane { z, 5
  pigment { granite color_map { [0 color rgb <0.75, 0.72, 0.68>] [1 color rgb <0.45, 0.43, 0.42>] } scale 1.5 }
  finish { diffuse 0.7 }
}

// The partition, edge-on to the camera.
box { <-0.12, 0, -6>, <0.0, 6, 5> pigment { color rgb <0.8, 0.78, 0.7> } finish { diffuse 0.7 } }

// The still life on the right: glass spheres and a metal bowl.
#declare Glass = material {
  texture { pigment { color rgbf <0.95, 0.98, 1.0, 0.92> } finish { specular 0.8 roughness 0.003 reflection { 0.05, 0.4 fresnel on } conserve_energy } }
  interior { ior 1.5 }
}
#declare Chrome = texture { pigment { color rgb 0.75 } finish { metallic diffuse 0.15 specular 0.9 roughness 0.002 reflection 0.75 } }
sphere { <1.1, 0.7, 0.6>, 0.7 material { Glass } }
sphere { <2.3, 0.5, 0.2>, 0.5 material { Glass } }
sphere { <1.8, 0.35, -0.8>, 0.35 texture { Chrome } }
difference {
  sphere { <1.3, 0.6, 2.0>, 1.0 }
  sphere { <1.3, 0.6, 2.0>, 0.93 }
  plane { y, 0.9 }
  texture { Chrome }
}
#declare I = 0;
#while (I < 6)
  cylinder { <0.5 + 0.45 * I, 0, 3.6>, <0.5 + 0.45 * I, 1.2 + 0.25 * mod(I, 3), 3.6>, 0.12
    material { Glass } }
  #declare I = I + 1;
#end

// The bouncing ball, on the left.
#declare R = 0.28;
#declare Height = 1.6 * abs(sin(2 * pi * clock));
#declare Squash = 1 - 0.25 * max(0, 1 - Height / 0.15);
sphere { 0, R
  pigment { color rgb <0.9, 0.2, 0.1> }
  finish { phong 0.5 }
  scale <1 / sqrt(Squash), Squash, 1 / sqrt(Squash)>
  translate <-2.2, R * Squash + Height, -1.2>
}
