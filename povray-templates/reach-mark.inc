#debug "\n@@pipov-reach {NONCE} {ID}@@\n"
