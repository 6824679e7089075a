#debug concat("\n@@pipov-frame ", str(frame_number, 0, 0), "@@\n")
