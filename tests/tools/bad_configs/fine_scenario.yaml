world: builtin:maze
resolution: 0.05
