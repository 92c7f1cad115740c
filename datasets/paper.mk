# The paper's campaign (`make -C datasets paper`): the 15 state points of datasets/scenes/
# through generate -> unshear -> vpdf -> msd-tensor -> ktcompare, and spectrum,
# integral-length and q6 beside them, then one table and the five figures.
# Results are keyed by the run setting, so STRAIN=200 does not overwrite the default's:
#   $(PAPER_WORK)/strain$(STRAIN)_every$(EVERY)/<scene>/{run,u,v,msd,kt,spectrum,length,q6}.h5
# Trajectories stay in PAPER_WORK (about 1 GB a scene at the default); the table and the
# figures go to datasets/paper/.

# Production strain (the paper: 200) and steps between frames (500: strain 0.01 at the
# paper's rate 1e-3 with dt 0.02); preparation strain (the scene files' 5; the paper: 200).
STRAIN ?= 20
EVERY ?= 500
PREP ?= 5
# D's fit window in lag strain, the same for every STRAIN; time blocks for the error bars
# (each must hold the window: STRAIN/BLOCKS >= 2).
FIT ?= 1,2
BLOCKS ?= 8
# q6 and the pair correlations on every Q6_EVERY-th, PAIRS_EVERY-th frame; threads per
# process (parallelism comes from make -j).
Q6_EVERY ?= 20
PAIRS_EVERY ?= 10
THREADS ?= 1
TIME ?= /usr/bin/time
PAPER_WORK ?= $(OUT)/paper
PHIS := 0.49 0.52 0.55 0.57 0.586
ENS := 0.5 0.7 0.9
SCENES := $(foreach p,$(PHIS),$(foreach e,$(ENS),phi$(p)_en$(e)))
SETTING := strain$(STRAIN)_every$(EVERY)
# ACCURACY="D_yy=2% D_xx=5%": each scene runs only as long as its targets need
# (`grantraj converge` from strain STRAIN, budget MAX_STRAIN; docs/tradeoffs.md) instead of
# the fixed STRAIN, with the same window and blocks; its results get a setting of their own.
ACCURACY ?=
MAX_STRAIN ?= 200
empty :=
space := $(empty) $(empty)
ifneq ($(strip $(ACCURACY)),)
SETTING := accuracy_$(subst =,-,$(subst %,pc,$(subst $(space),_,$(strip $(ACCURACY)))))_every$(EVERY)
endif
RUNS := $(PAPER_WORK)/$(SETTING)
PAPER_DIR := paper

# generate SCENE_FILE OUTPUT [--set ...] [PREFIX]: resumes from OUTPUT.ckpt after an
# interruption; OUTPUT.time gets wall, user and system seconds and the peak RSS in kB (GNU
# time); PREFIX (such as `nice -n 19`) goes before the command.
define generate
	mkdir -p $(dir $(2))
	$(timed) $(4) $(G) generate $(1) -q --threads $(THREADS) $(3) -o $(2) $$(test -e $(2).ckpt && echo --resume)
endef

# converge SCENE_FILE OUTPUT: to the ACCURACY targets (continues an interrupted one).
define converge
	mkdir -p $(dir $(2))
	$(timed) $(G) converge $(1) --threads $(THREADS) --set run.snapshot_every=$(EVERY) --set run.prep_strain=$(PREP) \
	  --start-strain $(STRAIN) --max-strain $(MAX_STRAIN) --fit-strain $(FIT) --msd-blocks $(BLOCKS) \
	  $(foreach t,$(ACCURACY),--target $(t)) -o $(2)
endef

$(RUNS)/%/run.h5: scenes/%.toml | $(G)
	$(if $(strip $(ACCURACY)),$(call converge,$<,$@),$(call generate,$<,$@,--set run.prod_strain=$(STRAIN) --set run.snapshot_every=$(EVERY) --set run.prep_strain=$(PREP)))

.PHONY: paper-runs
paper-runs: $(foreach s,$(SCENES),$(RUNS)/$(s)/run.h5)

# The analyses of one scene. Each reads a file and writes kilobytes that refer to it;
# TARGET.time holds its wall, user and system seconds and peak RSS (kB).
timed = $(TIME) -f "%e %U %S %M" -o $@.time
$(RUNS)/%/u.h5: $(RUNS)/%/run.h5
	$(timed) $(G) unshear -q --threads $(THREADS) $< -o $@
$(RUNS)/%/v.h5: $(RUNS)/%/u.h5
	$(timed) $(G) vpdf -q --threads $(THREADS) $< -o $@
$(RUNS)/%/msd.h5: $(RUNS)/%/v.h5
	$(timed) $(G) msd-tensor -q --threads $(THREADS) --fit-strain $(FIT) --blocks $(BLOCKS) $< -o $@
$(RUNS)/%/kt.h5: $(RUNS)/%/msd.h5
	$(timed) $(G) ktcompare -q $< -o $@
$(RUNS)/%/spectrum.h5: $(RUNS)/%/u.h5
	$(timed) $(G) spectrum -q --threads $(THREADS) $< -o $@
$(RUNS)/%/length.h5: $(RUNS)/%/u.h5
	$(timed) $(G) integral-length -q --threads $(THREADS) $< -o $@
$(RUNS)/%/length_pairs.h5: $(RUNS)/%/u.h5
	$(timed) $(G) integral-length -q --threads $(THREADS) --pairs --every $(PAIRS_EVERY) $< -o $@
$(RUNS)/%/q6.h5: $(RUNS)/%/u.h5
	$(timed) $(G) q6 -q --threads $(THREADS) --every $(Q6_EVERY) $< -o $@
# The estimator choices the paper leaves open (docs/results.md): D's window moving with
# the blocks (lag strain 1 to half a block),
# the spectrum as the paper computes it and with shells normalised per mode, dv about
# each frame's measured mean field.
MOVING_FIT := 1,$(shell awk 'BEGIN { print $(STRAIN) / $(BLOCKS) / 2 }')
$(RUNS)/%/msd_moving.h5: $(RUNS)/%/v.h5
	$(timed) $(G) msd-tensor -q --threads $(THREADS) --fit-strain $(MOVING_FIT) --blocks $(BLOCKS) $< -o $@
$(RUNS)/%/spectrum_paper.h5: $(RUNS)/%/u.h5
	$(timed) $(G) spectrum -q --threads $(THREADS) --keep-shot-noise --no-deconvolve $< -o $@
$(RUNS)/%/u_measured.h5: $(RUNS)/%/run.h5
	$(timed) $(G) unshear -q --threads $(THREADS) --mean-flow measured $< -o $@
$(RUNS)/%/v_measured.h5: $(RUNS)/%/u_measured.h5
	$(timed) $(G) vpdf -q --threads $(THREADS) $< -o $@
$(RUNS)/%/spectrum_mode.h5: $(RUNS)/%/u.h5
	$(timed) $(G) spectrum -q --threads $(THREADS) --shells mode-mean $< -o $@

ANALYSES := kt spectrum length length_pairs q6 msd_moving spectrum_paper spectrum_mode v_measured
SCENE_RESULTS := $(foreach s,$(SCENES),$(foreach a,$(ANALYSES),$(RUNS)/$(s)/$(a).h5))
FIGURES := $(foreach n,1 2 3 4 5,$(PAPER_DIR)/fig$(n).png $(PAPER_DIR)/fig$(n).pdf)

.SECONDARY:
.PHONY: paper
paper: $(PAPER_DIR)/results.tsv $(FIGURES) $(PAPER_DIR)/report.html

# One row per state point: every measured quantity with its error (paper_table.py).
$(PAPER_DIR)/results.tsv $(PAPER_DIR)/results.md $(PAPER_DIR)/checks.md &: $(SCENE_RESULTS) paper_table.py
	mkdir -p $(PAPER_DIR)
	$(PYTHON) paper_table.py $(RUNS) $(PAPER_DIR) $(SCENES)

$(FIGURES) &: $(PAPER_DIR)/results.tsv plot_paper.py
	$(PYTHON) plot_paper.py $(RUNS) $(PAPER_DIR)

# One page of the campaign (grantraj report): a scene's chain and its branches are one
# run (they share run.h5); the comparison table and each quantity against phi first.
REPORT_DOCS := $(foreach s,$(SCENES),$(foreach a,kt spectrum length length_pairs q6,$(RUNS)/$(s)/$(a).h5))
$(PAPER_DIR)/report.html: $(REPORT_DOCS) | $(G)
	mkdir -p $(PAPER_DIR)
	$(G) report --title "the paper's campaign, $(SETTING)" $(REPORT_DOCS) -o $@
