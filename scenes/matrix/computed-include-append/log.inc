// Included through a computed name by computed-include-append.pov: a side effect per frame.
#fopen Log "frames.log" append
#write (Log, "frame ", str(frame_number, 0, 0), " clock ", str(clock, 0, 4), "\n")
#fclose Log
