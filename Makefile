# radar_slam: the two commands are `make demo` (run the pipeline on the
# bundled recording and write the report) and `make test` (build and run every
# test). Everything else is a step of those. The workspace .ws/ holds links to
# the repository's entries (scripts/link_workspace.sh), never a link to the repository itself.
#
#   make setup   install Debian packages and the test virtualenv (idempotent)
#   make build   build the package in the workspace .ws/ (catkin_make)
#   make test    build, run all tests, print "N passed, N failed"
#   make bench   run the benchmarks and print their figures
#   make demo    the pipeline on the bundled lap -> out/demo/report.md
#   make bags    regenerate all scenarios (5 laps each) into bags/generated/
#   make experiments  the README's results tables (deskew vs speed, all scenarios)
#   make fuzz    libFuzzer targets, FUZZ_SECONDS each (default 60), FUZZ_PARALLEL (2) at a time
#   make sanitize  every gtest suite and rostest under ASan + UBSan (workspace .ws-asan; SAN_QUICK=1: a subset)

SHELL := /bin/bash
export PATH := /usr/bin:/bin:/usr/sbin:/sbin:$(PATH)
PKG_DIR := $(CURDIR)
WS ?= $(CURDIR)/.ws
JOBS ?= $(shell nproc)
SETUP_STAMP := $(WS)/.setup-done
ROS_ENV := source $(WS)/devel/setup.bash

.PHONY: setup build test bench demo bags experiments fuzz sanitize clean help

help:
	@sed -n '1,14p' Makefile

$(SETUP_STAMP): scripts/setup.sh scripts/requirements-test.txt
	bash scripts/setup.sh
	mkdir -p $(WS)/src && touch $(SETUP_STAMP)

setup:
	bash scripts/setup.sh
	mkdir -p $(WS)/src && touch $(SETUP_STAMP)

build: $(SETUP_STAMP)
	bash scripts/link_workspace.sh $(WS)
	cd $(WS) && catkin_make -DCMAKE_BUILD_TYPE=Release -DRADAR_SLAM_VENV=$(CURDIR)/.venv -j$(JOBS) 2>&1 | \
	  grep -vE '^(\[ *[0-9]+%\] (Built|Generating|Building|Linking)|make\[[0-9]\]: )' ; test $${PIPESTATUS[0]} -eq 0

test: build
	bash scripts/run_tests.sh $(WS)

bench: build
	cd $(WS) && catkin_make -j$(JOBS) radar_slam_benchmarks > /dev/null
	bash scripts/run_benchmarks.sh $(WS)

demo: build
	bash scripts/demo.sh $(WS)

experiments: build
	bash scripts/run_experiments.sh $(WS)

FUZZ_SECONDS ?= 60
fuzz: build
	FUZZ_SECONDS=$(FUZZ_SECONDS) bash scripts/fuzz.sh $(WS)

sanitize: $(SETUP_STAMP)
	SAN_JOBS=$(JOBS) bash scripts/sanitize.sh $(CURDIR)/.ws-asan

clean:
	rm -rf $(WS)

bags: build
	bash scripts/make_bags.sh $(WS)
