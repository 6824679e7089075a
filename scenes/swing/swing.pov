// Swing (after the pipov paper, section 4): a chain of metal balls hangs from a bar and
// swings from left to right in front of a reflecting vase. Static camera and lights; the
// vase, stand, floor and wall are the large constant part.
// Motion: a #declare chain turns clock into a phase; a #while loop builds the
// chain link by link, each link lagging a little behind the one above it.
#version 3.7;
global_settings { assumed_gamma 1.0 max_trace_level 8 }

camera { location <0, 3.0, -9.0> look_at <0, 2.2, 0> angle 48 }
light_source { <-6, 10, -8> color rgb 1.0 area_light <1.5, 0, 0>, <0, 0, 1.5>, 5, 5 adaptive 1 }
light_source { <7, 6, -9> color rgb 0.35 shadowless }
background { color rgb <0.2, 0.22, 0.28> }

// Floor and back wall.
plane { y, 0
  pigment { checker color rgb <0.7, 0.65, 0.55> color rgb <0.45, 0.35, 0.25> scale 0.8 }
  finish { diffuse 0.8 reflection 0.05 }
}
plane { z, 4
  pigment { gradient y color_map { [0 color rgb <0.55, 0.6, 0.7>] [1 color rgb <0.3, 0.35, 0.45>] } scale 6 }
  finish { diffuse 0.7 }
}

// The reflecting vase (a lathe), behind the chain.
lathe {
  cubic_spline
  12,
  <0.00, 0.00>, <0.00, 0.00>, <0.70, 0.05>, <0.95, 0.60>, <1.00, 1.20>, <0.75, 1.90>,
  <0.40, 2.40>, <0.35, 2.80>, <0.55, 3.20>, <0.60, 3.30>, <0.55, 3.35>, <0.55, 3.35>
  texture {
    pigment { color rgb <0.25, 0.35, 0.7> }
    finish { diffuse 0.3 specular 0.8 roughness 0.005 reflection { 0.15, 0.55 fresnel off } }
  }
  translate <0.4, 0, 2.2>
}

// The stand: two posts and a bar.
#declare Metal = texture { pigment { color rgb 0.6 } finish { metallic diffuse 0.3 phong 0.8 reflection 0.5 } }
#declare Top = 4.6;
union {
  cylinder { <-2.4, 0, -0.3>, <-2.4, Top, -0.3>, 0.08 }
  cylinder { < 2.4, 0, -0.3>, < 2.4, Top, -0.3>, 0.08 }
  cylinder { <-2.5, Top, -0.3>, <2.5, Top, -0.3>, 0.08 }
  texture { Metal }
}

// The #declare chain: clock -> phase -> amplitude; the loop turns them into link angles.
#declare Phase = 2 * pi * clock;
#declare Amplitude = 38;

// The chain: Links links of length L; link I lags Lag radians behind link I-1.
#declare Links = 6;
#declare L = 0.62;
#declare Lag = 0.18;
#declare P = <0, Top, -0.3>;
#declare I = 0;
#while (I < Links)
  #declare A = radians(Amplitude * sin(Phase - I * Lag));
  #declare Q = P + L * <sin(A), -cos(A), 0>;
  cylinder { P, Q, 0.025 texture { Metal } }
  sphere { Q, 0.17 + 0.03 * I
    texture { pigment { color rgb <0.85, 0.75, 0.5> } finish { metallic diffuse 0.25 specular 0.9 roughness 0.01 reflection 0.6 } }
  }
  #declare P = Q;
  #declare I = I + 1;
#end
