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

$(TRADE_WORK)/%/run.h5: $(TRADE_SCENE) | $(G)
	$(call generate,$<,$@,$(TRADE_BASE) $(SET_$*))

.PHONY: tradeoff-runs
tradeoff-runs: $(foreach v,$(TRADE_VARIANTS),$(TRADE_WORK)/$(v)/run.h5)

# Every analysis below is timed (`timed`, paper.mk); the 100-step run of strain 5 has
# room for two blocks only.
trade_blocks = $(if $(filter fine%,$*),2,$(BLOCKS))
TW := $(TRADE_WORK)
# Frames of strain S at a frame every strain 0.01: the first S/0.01 + 1.
TRADE_STRAINS := 5 10 20
frames_of = 0:$(shell echo $$(( $(1) * 100 + 1 )))
blocks_of = $(if $(filter 5,$(1)),2,$(if $(filter 10,$(1)),4,8))

$(TW)/%/u.h5: $(TW)/%/run.h5
	$(timed) $(G) unshear -q $< -o $@
$(TW)/%/v.h5: $(TW)/%/u.h5
	$(timed) $(G) vpdf -q $< -o $@
$(TW)/%/msd.h5: $(TW)/%/v.h5
	$(timed) $(G) msd-tensor -q --fit-strain $(FIT) --blocks $(trade_blocks) $< -o $@
$(TW)/%/kt.h5: $(TW)/%/msd.h5
	$(timed) $(G) ktcompare -q $< -o $@
$(TW)/%/spectrum.h5: $(TW)/%/u.h5
	$(timed) $(G) spectrum -q $< -o $@
# Production strain: the reference's first 5, 10 and 20 strain units.
$(TW)/ref/v_S%.h5: $(TW)/ref/u.h5
	$(timed) $(G) vpdf -q --frames $(call frames_of,$*) $< -o $@
$(TW)/ref/msd_S%.h5: $(TW)/ref/v_S%.h5
	$(timed) $(G) msd-tensor -q --fit-strain $(FIT) --blocks $(call blocks_of,$*) --frames $(call frames_of,$*) $< -o $@
$(TW)/ref/kt_S%.h5: $(TW)/ref/msd_S%.h5
	$(timed) $(G) ktcompare -q $< -o $@
$(TW)/ref/spectrum_S%.h5: $(TW)/ref/u.h5
	$(timed) $(G) spectrum -q --frames $(call frames_of,$*) $< -o $@
# unshear's quadrature against the exact integral recorded by the generator.
$(TW)/%/msd_exact.h5: $(TW)/%/v.h5
	$(timed) $(G) msd-tensor -q --field nonaffine_displacement_exact --fit-strain $(FIT) --blocks $(trade_blocks) $< -o $@
# The exact displacement keeps the centre-of-mass drift; unshear removes it unless
# --keep-drift: the quadrature is compared with the drift kept on both sides.
$(TW)/%/u_keep.h5: $(TW)/%/run.h5
	$(timed) $(G) unshear -q --keep-drift $< -o $@
$(TW)/%/msd_keep.h5: $(TW)/%/u_keep.h5
	$(timed) $(G) msd-tensor -q --fit-strain $(FIT) --blocks $(trade_blocks) $< -o $@
# Frame intervals of 500, 2500 and 5000 steps from the 100-step run: the trajectory
# itself thinned (through a LAMMPS dump, bit for bit), then unshear's quadrature on it;
# and the exact displacement thinned.
$(TW)/fine_every%/run.h5: $(TW)/fine/run.h5
	mkdir -p $(dir $@)
	$(G) export-lammps -q --every $* $< | $(G) import-lammps -q -o $@
$(TW)/fine/msd_exact_every%.h5: $(TW)/fine/v.h5
	$(timed) $(G) msd-tensor -q --field nonaffine_displacement_exact --fit-strain $(FIT) --blocks 2 --every $* $< -o $@
# float32 storage of positions and velocities (as a single-precision dump or XTC keeps them).
$(TW)/L10_float32/run.h5: $(TW)/L10/run.h5 float32_copy.py
	mkdir -p $(dir $@)
	$(PYTHON) float32_copy.py $< $@
# The spectrum's grid and kernel, on the reference's first strain 20, every 10th frame.
SPECTRUM_CHOICES := 0.25_cic 0.5_ngp 0.5_cic 0.5_tsc 1_cic
$(TW)/ref/spectrum_cell%.h5: $(TW)/ref/u.h5
	$(timed) $(G) spectrum -q --frames $(call frames_of,20) --every 10 \
	  --cell $(word 1,$(subst _, ,$*)) --assignment $(word 2,$(subst _, ,$*)) $< -o $@

TRADE_RESULTS := $(foreach v,$(TRADE_VARIANTS) L10_float32,$(TW)/$(v)/kt.h5 $(TW)/$(v)/spectrum.h5) \
  $(foreach k,5 25 50,$(TW)/fine_every$(k)/msd.h5 $(TW)/fine_every$(k)/msd_keep.h5) \
  $(TW)/ref/msd_keep.h5 $(TW)/fine/msd_keep.h5 \
  $(foreach s,$(TRADE_STRAINS),$(TW)/ref/kt_S$(s).h5 $(TW)/ref/spectrum_S$(s).h5) \
  $(TW)/ref/msd_exact.h5 $(TW)/fine/msd_exact.h5 $(foreach k,5 25 50,$(TW)/fine/msd_exact_every$(k).h5) \
  $(foreach c,$(SPECTRUM_CHOICES),$(TW)/ref/spectrum_cell$(c).h5)

.PHONY: tradeoffs
tradeoffs: ../docs/tradeoffs.md
../docs/tradeoffs.md ../docs/tradeoffs.png &: $(TRADE_RESULTS) tradeoffs.py
	$(PYTHON) tradeoffs.py report $(TW) ../docs
