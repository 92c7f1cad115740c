# The shear-rate sweep (`make -C datasets rates`, docs/regime.md): is the paper's rate in
# its rate-independent regime? phi in RATE_PHIS at e_n = 0.7, L = RATE_L, at every rate of
# RATES, the same strains and a frame at the same strain interval for each rate:
#   $(RATE_WORK)/phi<phi>/rate<rate>/{run,u,v,msd,kt}.h5
# and one table, datasets/regime/rates.tsv (regime_table.py), and its figure.
# A rate costs 1/rate per unit strain: 1e-6 is 1000x the paper's 1e-3. The slowest rates
# take their own strains (RATE_SLOW_*): make keeps finished runs and an interrupted
# generate resumes from its checkpoint (RATE_WORK outside the work tree keeps them for
# a later session on the same machine).
RATE_WORK ?= $(OUT)/regime
RATES ?= 5e-3 2e-3 1e-3 3e-4 1e-4 1e-5 1e-6
RATE_PHIS ?= 0.55 0.57 0.586
RATE_L ?= 10
RATE_PREP ?= 3
RATE_STRAIN ?= 10
# The strain between frames: 0.015 is a whole number of steps at every rate above
# (steps = 0.015 / (rate dt), dt 0.02).
RATE_DSTRAIN ?= 0.015
# Rates slower than RATE_SLOW_BELOW run RATE_SLOW_PREP + RATE_SLOW_STRAIN (the
# "as long as is affordable" of the issue; docs/regime.md says what they reached).
RATE_SLOW_BELOW ?= 5e-6
RATE_SLOW_PREP ?= 1
RATE_SLOW_STRAIN ?= 2
RATE_FIT ?= 1,2
RATE_NICE ?= nice -n 5
REGIME_DIR := regime

rate_of = $(patsubst rate%,%,$(notdir $(patsubst %/,%,$(dir $(1)))))
phi_of = $(patsubst phi%,%,$(notdir $(patsubst %/,%,$(dir $(patsubst %/,%,$(dir $(1)))))))
rate_slow = $(shell awk 'BEGIN { print ($(1) < $(RATE_SLOW_BELOW)) ? 1 : 0 }')
rate_every = $(shell awk 'BEGIN { printf "%d", $(RATE_DSTRAIN) / ($(1) * 0.02) + 0.5 }')
rate_strains = $(if $(filter 1,$(call rate_slow,$(1))),--set run.prep_strain=$(RATE_SLOW_PREP) --set run.prod_strain=$(RATE_SLOW_STRAIN),--set run.prep_strain=$(RATE_PREP) --set run.prod_strain=$(RATE_STRAIN))
# Time blocks for the errors: each must hold the fit window (strain 10 / 4 = 2.5 > 2).
RATE_BLOCKS ?= 4
rate_blocks = $(if $(filter 1,$(call rate_slow,$(1))),2,$(RATE_BLOCKS))
# A checkpoint every 5e6 steps: a few minutes of one core at L = 10 (1e-6: strain 0.1).
RATE_CKPT ?= 5000000
# The slow runs' window: 2 blocks of strain 1 each must hold it.
RATE_SLOW_FIT ?= 0.5,0.9
rate_fit = $(if $(filter 1,$(call rate_slow,$(1))),$(RATE_SLOW_FIT),$(RATE_FIT))

RATE_RUNS := $(foreach p,$(RATE_PHIS),$(foreach r,$(RATES),$(RATE_WORK)/phi$(p)/rate$(r)))

$(RATE_WORK)/%/run.h5: | $(G)
	$(call generate,scenes/phi$(call phi_of,$@)_en0.7.toml,$@,--set box.L=$(RATE_L) --set run.shear_rate=$(call rate_of,$@) \
	  --set run.snapshot_every=$(call rate_every,$(call rate_of,$@)) --set run.checkpoint_every=$(RATE_CKPT) \
	  $(call rate_strains,$(call rate_of,$@)),$(RATE_NICE))

$(RATE_WORK)/%/u.h5: $(RATE_WORK)/%/run.h5
	$(timed) $(G) unshear -q $< -o $@
$(RATE_WORK)/%/v.h5: $(RATE_WORK)/%/u.h5
	$(timed) $(G) vpdf -q $< -o $@
$(RATE_WORK)/%/msd.h5: $(RATE_WORK)/%/v.h5
	$(timed) $(G) msd-tensor -q --fit-strain $(call rate_fit,$(call rate_of,$@)) --blocks $(call rate_blocks,$(call rate_of,$@)) $< -o $@
$(RATE_WORK)/%/kt.h5: $(RATE_WORK)/%/msd.h5
	$(timed) $(G) ktcompare -q $< -o $@

.PHONY: rates rate-runs rate-analyses rates-table
rate-runs: $(foreach r,$(RATE_RUNS),$(r)/run.h5)
rate-analyses: $(foreach r,$(RATE_RUNS),$(r)/kt.h5)
rates: $(REGIME_DIR)/rates.tsv $(REGIME_DIR)/rates.png $(REGIME_DIR)/rates.md

$(REGIME_DIR)/rates.tsv: $(foreach r,$(RATE_RUNS),$(r)/kt.h5) regime_table.py
	mkdir -p $(REGIME_DIR)
	$(PYTHON) regime_table.py $@ $(RATE_RUNS)
# The table and figure of the runs finished so far (a row per finished run; the table's
# rows of runs not in RATE_WORK stay).
rates-table:
	mkdir -p $(REGIME_DIR)
	$(PYTHON) regime_table.py --keep $(REGIME_DIR)/rates.tsv $(RATE_RUNS)
	$(PYTHON) plot_regime.py $(REGIME_DIR)/rates.tsv $(REGIME_DIR)/rates.png
	$(PYTHON) regime_summary.py $(REGIME_DIR)/rates.tsv $(REGIME_DIR)/rates.md

$(REGIME_DIR)/rates.png: $(REGIME_DIR)/rates.tsv plot_regime.py
	$(PYTHON) plot_regime.py $< $@
$(REGIME_DIR)/rates.md: $(REGIME_DIR)/rates.tsv regime_summary.py
	$(PYTHON) regime_summary.py $< $@

# The paper's second series (`make -C datasets pressure`): the pressure held at that of
# phi = 0.55 at 1e-3 by a rate per phi (regime/pressure_rates.tsv, pressure_rates.py,
# from the sweep's p(rate)); the paper's scenes at L = 20, e_n = 0.7, preparation PREP and
# production STRAIN (paper.mk), a frame about every strain 0.01. A phi whose pressure
# cannot fall to the target (a quasi-static floor in the sweep) is listed, not run.
PRESSURE_WORK ?= $(OUT)/pressure
PRESSURE_PHIS ?= 0.49 0.52 0.55 0.57 0.586
PRESSURE_RATES_TSV := $(REGIME_DIR)/pressure_rates.tsv
pressure_rate = $(shell awk -F'\t' '$$1 == "$(1)" { print $$2 }' $(PRESSURE_RATES_TSV) 2>/dev/null)
PRESSURE_RUN_PHIS = $(shell awk -F'\t' 'NR > 2 && $$3 !~ /^unreachable/ { print $$1 }' $(PRESSURE_RATES_TSV) 2>/dev/null)
PRESSURE_RUNS = $(foreach p,$(PRESSURE_RUN_PHIS),$(PRESSURE_WORK)/phi$(p))
pressure_every = $(shell awk 'BEGIN { printf "%d", 0.01 / ($(1) * 0.02) + 0.5 }')

# The campaign's and the sweep's tables are read as committed: as prerequisites they would
# rerun the campaign and the sweep. `make -C datasets pressure-rates` rewrites the rates
# after either changes.
.PHONY: pressure-rates
pressure-rates:
	mkdir -p $(REGIME_DIR)
	$(PYTHON) pressure_rates.py $(PAPER_DIR)/results.tsv $(if $(wildcard $(REGIME_DIR)/rates.tsv),$(REGIME_DIR)/rates.tsv,-) $(PRESSURE_RATES_TSV) $(PRESSURE_PHIS)
$(PRESSURE_RATES_TSV):
	$(MAKE) pressure-rates

$(PRESSURE_WORK)/phi%/run.h5: | $(G) $(PRESSURE_RATES_TSV)
	$(call generate,scenes/phi$*_en0.7.toml,$@,--set run.shear_rate=$(call pressure_rate,$*) \
	  --set run.snapshot_every=$(call pressure_every,$(call pressure_rate,$*)) --set run.prep_strain=$(PREP) \
	  --set run.prod_strain=$(STRAIN),$(RATE_NICE))
$(PRESSURE_WORK)/%/u.h5: $(PRESSURE_WORK)/%/run.h5
	$(timed) $(G) unshear -q $< -o $@
$(PRESSURE_WORK)/%/v.h5: $(PRESSURE_WORK)/%/u.h5
	$(timed) $(G) vpdf -q $< -o $@
$(PRESSURE_WORK)/%/msd.h5: $(PRESSURE_WORK)/%/v.h5
	$(timed) $(G) msd-tensor -q --fit-strain $(FIT) --blocks $(BLOCKS) $< -o $@
$(PRESSURE_WORK)/%/kt.h5: $(PRESSURE_WORK)/%/msd.h5
	$(timed) $(G) ktcompare -q $< -o $@

.PHONY: pressure pressure-runs
pressure-runs: $(foreach r,$(PRESSURE_RUNS),$(r)/run.h5)
pressure: $(REGIME_DIR)/pressure.tsv $(REGIME_DIR)/pressure.png
$(REGIME_DIR)/pressure.tsv: $(foreach r,$(PRESSURE_RUNS),$(r)/kt.h5) regime_table.py
	$(PYTHON) regime_table.py $@ $(PRESSURE_RUNS)
$(REGIME_DIR)/pressure.png: $(REGIME_DIR)/pressure.tsv plot_pressure.py
	$(PYTHON) plot_pressure.py $(PAPER_DIR)/results.tsv $< $@

# A run still going, analysed as far as it has got (`make -C datasets rates-partial`):
# its in-progress file's production frames copied to partial/run.h5 and put through
# the same chain with 2 blocks; the table marks such rows by their strain.
RATE_PARTIAL ?=
.PHONY: rates-partial
rates-partial: $(foreach r,$(RATE_PARTIAL),$(r)/partial/kt.h5)
$(RATE_WORK)/%/partial/run.h5: FORCE
	mkdir -p $(dir $@)
	cp $(RATE_WORK)/$*/run.h5.part $@
$(RATE_WORK)/%/partial/kt.h5: $(RATE_WORK)/%/partial/run.h5
	$(G) unshear -q $< | $(G) vpdf -q | $(G) msd-tensor -q --fit-strain $(RATE_FIT) --blocks 2 | $(G) ktcompare -q -o $@
.PHONY: FORCE
FORCE:
