box { {MIN}, {MAX} no_shadow texture { pigment { rgb 1000000 } finish { ambient 0 diffuse 0 specular 0 phong 0 reflection 0 emission 1 } } }
