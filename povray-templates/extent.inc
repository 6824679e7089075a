#declare Pipov_O{ID} = {STATEMENT}
#declare Pipov_Min = min_extent(Pipov_O{ID}); #declare Pipov_Max = max_extent(Pipov_O{ID});
#debug concat("\n@@pipov-ext {ID}@@\n", str(Pipov_Min.x, 0, 9), "\n", str(Pipov_Min.y, 0, 9), "\n", str(Pipov_Min.z, 0, 9), "\n", str(Pipov_Max.x, 0, 9), "\n", str(Pipov_Max.y, 0, 9), "\n", str(Pipov_Max.z, 0, 9), "\n")
object { Pipov_O{ID} }
