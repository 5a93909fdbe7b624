world: w.world
bounds: &b {min: *b}
