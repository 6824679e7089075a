// An include found along Library_Path.
#declare Speed = clock * 2;
cylinder { 0, y, 1 translate x*Speed }
plane { y, 0 }
#local Hidden = clock;
