# The speed-accuracy study (`make -C datasets tradeoffs`, docs/tradeoffs.md): the paper's
# phi = 0.57, e_n = 0.7 scene run with one choice changed at a time.
#   ref       production strain 50 (truncated to 5, 10, 20 by msd-tensor --frames), the
#             exact non-affine displacement recorded beside unshear's quadrature
#   L10       box L = 10 (1078 grains) instead of 20 (8623)
#   dt0.01    dt 0.01 and dt0.04: dt 0.04 (the scene's 0.02 is about t_c/100)
#   rate2e-3  shear rate 2e-3 and rate5e-3: 5e-3 (the paper's 1e-3; the demo's 5e-3)
#   fine      a frame every 100 steps through strain 5, the exact displacement recorded:
#             frame intervals of 100-5000 steps by msd-tensor --every
# Every variant but ref runs strain 20 with frames every strain 0.01.
TRADE_WORK ?= $(OUT)/tradeoffs
TRADE_SCENE := scenes/phi0.57_en0.7.toml
TRADE_VARIANTS := ref dt0.01 fine L10 rate5e-3 rate2e-3 dt0.04
TRADE_BASE := --set run.prep_strain=5 --set run.prod_strain=20
SET_ref := --set run.prod_strain=50 --set record.nonaffine=true
SET_fine := --set run.prod_strain=5 --set run.snapshot_every=100 --set record.nonaffine=true
SET_L10 := --set box.L=10
SET_dt0.01 := --set run.dt=0.01 --set run.snapshot_every=1000
SET_dt0.04 := --set run.dt=0.04 --set run.snapshot_every=250
SET_rate2e-3 := --set run.shear_rate=2e-3 --set run.snapshot_every=250
SET_rate5e-3 := --set run.shear_rate=5e-3 --set run.snapshot_every=100

$(TRADE_WORK)/%/run.h5: $(TRADE_SCENE)
	$(call generate,$<,$@,$(TRADE_BASE) $(SET_$*))

.PHONY: tradeoff-runs
tradeoff-runs: $(foreach v,$(TRADE_VARIANTS),$(TRADE_WORK)/$(v)/run.h5)
