# Regenerates the demo's document, tables and figures (`make -C datasets`), and the
# shipped LAMMPS dump (`make -C datasets dump`). Outputs of the demo go to ../out/.
OUT ?= ../out
G ?= ../build/tools/grantraj
PYTHON ?= /usr/bin/python3

.PHONY: all demo dump clean

include paper.mk tradeoffs.mk

all: demo
demo: $(OUT)/msd.png

$(OUT)/msd.png $(OUT)/vpdf.png $(OUT)/demo.h5: demo.sh plot_demo.py lammps/sheared_box/in.lammps
	bash demo.sh $(OUT)

dump:
	$(MAKE) -C lammps/sheared_box

clean:
	rm -f $(OUT)/msd.png $(OUT)/vpdf.png $(OUT)/demo.h5 $(OUT)/msd.tsv $(OUT)/vpdf.tsv $(OUT)/dump.demo.txt $(OUT)/log.lammps
