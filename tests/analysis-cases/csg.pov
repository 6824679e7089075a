#declare Thing = sphere { 0, 1 }
union {
  sphere { 0, 1 }
  box { -1, 1 }
  difference { cylinder { 0, y, 1 } sphere { y, 0.5 } }
}
object { Thing translate x }
union {
  light_source { <0, 2, 0> color rgb 1 }
  sphere { 0, 0.2 }
}
#declare Lamp = light_group { light_source { 0, 1 } sphere { 0, 1 } }
object { Lamp }
plane { y, 0 }
union { plane { x, 0 } sphere { 0, 1 } }
plane { z, 0 clipped_by { box { -1, 1 } } }
intersection { plane { y, 0 } sphere { 0, 1 } bounded_by { sphere { 0, 1 } } }
box { -10, 10 inverse }
quartic { <1,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0> }
#declare Floor = plane { y, -1 }
object { Floor }
#default { finish { ambient 0.1 } }
fog { distance 10 }
media { scattering { 1, 0.1 } }
intersection { box { -1, 1 } cylinder { -z, z, 0.5 inverse } }
