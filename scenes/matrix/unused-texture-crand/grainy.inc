// A texture with crand (random per intersection: not window-invariant), as textures.inc has.
#declare Grainy = texture {
  pigment { color rgb <0.7, 0.6, 0.4> }
  finish { crand 0.2 diffuse 0.7 }
}
