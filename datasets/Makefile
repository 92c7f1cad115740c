# make -C datasets [demo]: the demo's document, table and figures (in ../out/);
# make -C datasets paper: the paper's 15 state points, results.tsv and fig1-fig5 in
#   paper/ (paper.mk; STRAIN=200 for the paper's length);
# make -C datasets tradeoffs: the speed-accuracy study, ../docs/tradeoffs.md (tradeoffs.mk);
# make -C datasets rates: the shear-rate sweep, regime/rates.tsv and .png (regime.mk);
# make -C datasets dump: the shipped LAMMPS dump.
OUT ?= ../out
G ?= ../build/tools/grantraj
PYTHON ?= /usr/bin/python3

.PHONY: all demo dump clean
.DEFAULT_GOAL := demo

include paper.mk tradeoffs.mk regime.mk

all: demo
demo: $(OUT)/msd.png

# The tools, built as the README's setup builds them when they are missing (order-only
# below: a rebuilt binary does not recompute finished results).
$(G):
	bash ../cmake/build.sh $(abspath $(dir $(G))/..)

$(OUT)/msd.png $(OUT)/vpdf.png $(OUT)/spectrum.png $(OUT)/report.html $(OUT)/demo.h5 &: demo.sh scenes/demo.toml
	bash demo.sh $(OUT)

dump:
	$(MAKE) -C lammps/sheared_box

clean:
	rm -f $(OUT)/*.png $(OUT)/*.svg $(OUT)/report.html $(OUT)/demo.h5 $(OUT)/msd.tsv $(OUT)/vpdf.tsv $(OUT)/dump.demo.txt $(OUT)/log.lammps
