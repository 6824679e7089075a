#declare Red = rgb <1, 0, 0>;
