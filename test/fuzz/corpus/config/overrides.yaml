curve:
  node_spacing: 0.02
  singular_only: false
run:
  threads: 2
  render: no
