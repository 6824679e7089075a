// Balls (after the pipov paper, section 4): two balls stay fixed while three others roll
// around them on a reflective checkered floor. Static camera and lights; large parts of
// the image stay the same in every frame.
// Motion: the rolling balls are placed by a #while loop that calls the RollingBall macro;
// each ball's texture turns with the distance it has rolled, so it visibly rolls.
#version 3.7;
global_settings { assumed_gamma 1.0 }
#include "transforms.inc"

camera { location <0, 3.4, -8.0> look_at <0, 0.7, 0.4> angle 50 }
light_source { <-6, 10, -7> color rgb 1.0 area_light <1.2, 0, 0>, <0, 0, 1.2>, 4, 4 adaptive 1 }
light_source { <6, 5, -9> color rgb 0.3 shadowless }
background { color rgb <0.55, 0.65, 0.85> }

// Reflective floor.
plane { y, 0
  pigment { checker color rgb <0.85, 0.85, 0.8> color rgb <0.2, 0.25, 0.3> scale 1.0 }
  finish { diffuse 0.8 reflection 0.25 }
}

// The two balls that stay put.
sphere { <-1.0, 1.0, 0.8>, 1.0
  pigment { color rgb <0.8, 0.15, 0.1> }
  finish { phong 0.6 reflection 0.1 }
}
sphere { <1.2, 0.8, 0.6>, 0.8
  pigment { color rgb 0.9 }
  finish { diffuse 0.2 reflection 0.7 phong 0.9 }
}

// A ball of radius R rolling on the floor: centre on a circle (radii RX, RZ around
// Centre) at angle A (radians). The texture spins about the axis perpendicular to the
// direction of travel by the rolled distance divided by R.
#macro RollingBall(Centre, RX, RZ, A, R, Col)
  #local P = Centre + <RX * cos(A), R, RZ * sin(A)>;
  #local Dir = vnormalize(<-RX * sin(A), 0, RZ * cos(A)>);
  #local Axis = vcross(y, Dir);
  #local Rolled = A * (RX + RZ) / 2 / R;
  sphere { 0, R
    texture {
      pigment { checker color rgb Col color rgb 0.95 scale 0.5 * R }
      finish { phong 0.7 reflection 0.08 }
    }
    Axis_Rotate_Trans(Axis, degrees(Rolled))
    translate P
  }
#end

#declare Balls = 3;
#declare I = 0;
#while (I < Balls)
  RollingBall(<0.1, 0, 0.7>, 3.2, 2.3, 2 * pi * (clock + I / Balls), 0.45,
              <0.15 + 0.35 * I, 0.45, 0.9 - 0.35 * I>)
  #declare I = I + 1;
#end
