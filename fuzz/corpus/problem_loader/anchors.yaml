name: &a x
robot: &r {type: planar_flexible_chain}
start: *r
