flight:
  sample_spacing: .inf
