# Regenerates dump.sheared.gz from in.lammps (see README.md).
# Serial on purpose: the deck draws diameters with atom-style random(), whose
# stream depends on the number of MPI ranks. gzip -n leaves the name and time
# stamp out of the gzip header, so the same lmp and gzip give the same bytes.

LMP  ?= lmp
GZIP ?= gzip

.DELETE_ON_ERROR:

dump.sheared.gz: in.lammps
	rm -f dump.sheared
	$(LMP) -in in.lammps -log log.lammps -screen none
	$(GZIP) -n -9 -c dump.sheared > $@
	rm -f dump.sheared

clean:
	rm -f dump.sheared log.lammps

.PHONY: clean
