#declare Pipov_O{ID} = {STATEMENT}
#debug concat("\n@@pipov-ext {ID}@@ ", vstr(3, min_extent(Pipov_O{ID}), ",", 0, 9), " ", vstr(3, max_extent(Pipov_O{ID}), ",", 0, 9), "\n")
object { Pipov_O{ID} }
