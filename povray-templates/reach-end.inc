#debug concat("\n@@pipov-reach-end {NONCE} ", str(frame_number, 0, 0), "@@\n")
