world:
  tag: {id: 0, size: 0.08}
  t_M_w: {[t]: [0, 0, 0]}
