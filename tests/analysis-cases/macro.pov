#macro Ball(P)
  sphere { P, 1 }
#end
#macro Ring(R)
  torus { R, 0.1 }
#end
#declare Glob = clock * 3;
#macro Mover()
  box { <Glob, 0, 0>, 1 }
#end
Ball(<clock, 0, 0>)
object { Ring(1) pigment { rgb 1 } }
object { Mover() }
cone { 0, 1, y, 0 }
