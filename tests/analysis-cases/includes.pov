#include "colors.inc"
#include "moving.inc"
sphere { <Speed, 0, 0>, 1 pigment { Red } }
box { -1, 1 }
#include "missing-file.inc"
#include concat("frame", str(frame_number, 0, 0), ".inc")
