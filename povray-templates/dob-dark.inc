box { {MIN}, {MAX} texture { pigment { rgb 0 } finish { ambient 0 diffuse 0 specular 0 phong 0 reflection 0 emission 0 } } }
