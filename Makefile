# landscape-slam: the two quick-start commands.
#   make demo   install missing packages, build, run the main job on the bundled sample
#   make test   install missing packages, build, run every test
BUILD ?= build
JOBS ?= $(shell nproc)
BUILD_TYPE ?= Release
SAMPLE := data/sample/sample.log
DEMO_OUT := $(BUILD)/demo

.PHONY: all deps configure build test demo results clean

all: build

deps:
	scripts/install-deps

configure: deps
	cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=$(BUILD_TYPE)

build: configure
	cmake --build $(BUILD) -j $(JOBS)

test: build
	cd $(BUILD) && ctest --output-on-failure -j $(JOBS)

demo: build
	$(BUILD)/bin/landscape info $(SAMPLE)
	$(BUILD)/bin/landscape convert $(SAMPLE) --out $(DEMO_OUT)/clouds --merged
	$(BUILD)/bin/landscape classify $(SAMPLE) --out $(DEMO_OUT)/labels.csv --json $(DEMO_OUT)/classify.json --png $(DEMO_OUT)/scans
	$(BUILD)/bin/landscape eval labels $(DEMO_OUT)/labels.csv data/sample/sample.labels.csv
	@echo
	@echo "demo outputs: $(DEMO_OUT)/clouds/NNNNNN.pcd (one cloud per scan, VIEWPOINT = laser pose)"
	@echo "              $(DEMO_OUT)/clouds/merged.pcd (every scan in the odometry frame)"
	@echo "              $(DEMO_OUT)/labels.csv (static / dynamic / invalid for every beam), classify.json"
	@echo "              $(DEMO_OUT)/scans/scan_N.png (scans with people: static green, dynamic red)"

results: build
	scripts/results

clean:
	rm -rf $(BUILD)
