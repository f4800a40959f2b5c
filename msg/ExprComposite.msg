# A numerical expression; composite type (2/2): tokens in prefix notation.
farmbot_rosplan/ExprBase[] tokens
