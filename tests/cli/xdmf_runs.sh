# Four small runs whose slurry.xmf the XDMF and ParaView tests read: make_xdmf_runs DIR writes
# DIR/cartesian2 (advect), DIR/cavity (2-D NS), DIR/axisymmetric (Couette with swirl) and
# DIR/cartesian3 (3-D Taylor-Green), each with three steps, on grids whose axes differ in origin,
# spacing or count. XDMF_RUNS lists them.
XDMF_RUNS="cartesian2 cavity axisymmetric cartesian3"
# Needs lib.sh ($SLURRY, $SRC, expect).
make_xdmf_runs() {
  local dir=$1
  expect 0 "a 2-D run" -- "$SLURRY" run "$SRC/scenes/advect.toml" --out "$dir/cartesian2" --threads 2 \
    --set grid.n=[16,8] --set grid.lo=[0.5,-1.0] --set grid.hi=[2.5,0.6] \
    --set time.t_end=0.05 --set output.interval=0.025
  expect 0 "a 2-D NS run" -- "$SLURRY" run "$SRC/scenes/cavity.toml" --out "$dir/cavity" --threads 2 \
    --set grid.n=[8,6] --set grid.hi=[1.0,0.75] --set time.t_end=0.02 --set output.interval=0.01
  expect 0 "an axisymmetric run" -- "$SLURRY" run "$SRC/scenes/couette.toml" --out "$dir/axisymmetric" \
    --threads 2 --set grid.n=[8,4] --set time.t_end=0.2 --set output.interval=0.1
  expect 0 "a 3-D run" -- "$SLURRY" run "$SRC/scenes/taylor_green.toml" --out "$dir/cartesian3" --threads 2 \
    --set grid.geometry=cartesian3 --set grid.n=[8,6,4] \
    --set grid.lo=[-3.141592653589793,0.0,1.0] --set grid.hi=[3.141592653589793,6.283185307179586,2.0] \
    --set time.t_end=0.1 --set output.interval=0.05
}
