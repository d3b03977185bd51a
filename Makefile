# landscape-slam: the two quick-start commands.
#   make demo   install missing packages, build, run the main job on the bundled sample
#   make test   install missing packages, build, run every test
BUILD ?= build
JOBS ?= $(shell nproc)
BUILD_TYPE ?= Release
SAMPLE := data/sample/sample.log
DEMO_OUT := $(BUILD)/demo

.PHONY: all deps configure build test test-sanitize fuzz hostile-inputs demo results results-real scaling clean

all: build

deps:
	scripts/install-deps

# lld links the test programs, each of which links the whole library, in a quarter of the time of
# the default linker (test_slam: 0.9 s against 3.7 s).
LINKER_FLAGS ?= -DCMAKE_EXE_LINKER_FLAGS=-fuse-ld=lld -DCMAKE_SHARED_LINKER_FLAGS=-fuse-ld=lld
configure: deps
	cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=$(BUILD_TYPE) $(LINKER_FLAGS)

build: configure
	cmake --build $(BUILD) -j $(JOBS)

test: build
	cd $(BUILD) && ctest --output-on-failure -j $(JOBS)

# The gtest suite under ASan + UBSan (separate build folder, no benchmarks, no Python package: an
# instrumented extension needs the ASan runtime preloaded into python; the downstream packaging
# test runs in `make test`). Any report fails the run. -O1 with line tables only (-g1): what the
# sanitizers' reports need, and about 0.6x the compile time of -O2 -g (cloud_io.cpp: 54 s against
# 86 s), which CI's time limit needs. gcc: clang's build with libFuzzer's coverage as well (one
# build for both) ran the CLI tests 3.5x slower (the comparison callbacks), more than it saved.
SANITIZE_BUILD ?= build-sanitize
SANITIZE_FLAGS ?= -O1 -g1 -DNDEBUG
# Every test runs under the sanitizers but the downstream packaging test and these end-to-end
# runs of long inputs (33-100 s each there, 1190 of the suite's 1700 CPU seconds): the classify
# and slam pipeline they drive on 2D logs is what the pipeline fuzz target runs under the same
# sanitizers (the bag reader has its own), and the 3D path keeps its real-data run (RealKitti).
# `make test-sanitize SANITIZE_SKIP=downstream_find_package` runs them too (about 10 min more).
space := $(empty) $(empty)
SANITIZE_SKIP ?= downstream_find_package \
  SlamCli\.WritesTrajectoryLabelsAndSummaryForTheSample SlamCli\.TheSameInputGivesByteIdenticalOutputs \
  SlamCli\.Loop5ClosesItsLoopWithTheDefaultSearch SlamCli\.TheCorrelativeFrontEndTracksTheSampleToo \
  SlamFrontEnd\.AnOdometryWrongForOneStepDoesNotBendACorner SlamFrontEnd\.OnASparseLogTheSpanAdmitsNoDrift \
  SlamFrontEnd\.AMatchTheSubmapBarelySupportsDoesNotOverruleTheOdometry SlamLoops\.ALongPathWithoutAClosureWidensTheLoopSearch \
  SlamLoops\.ClosuresTheGraphAgreesWithWaitForOneOptimisation \
  CliTrajectories\.EveryTumTheProjectWritesIsReadByEvosRules \
  CliMessages\.RepeatedWarningsAreCountedOctoMapIsQuietAndFoldersAreMade \
  CliOutputs\.ABareFileNameIsWrittenInTheWorkingFolder \
  CliProbeFindings\.AnOutFolderHoldsExactlyTheLastRunsProductsAndTheUsersFiles \
  CliProbeFindings\.APipeNeedsItsFormatAndIsThenReadWhole \
  Lidar3D\.TheFilterKeepsTheStaticPointsAndTheCombinationRemovesMoreThanTheOctoMapBaseline \
  Lidar3D\.SlamOnASequenceCorrectsTheOdometryDrift SlamCli\.NoFilterSkipsTheClassifierAndReportsWhatTheFilterDid \
  CliClassify\.LabelsEveryBeamOfTheBundledSampleWithSummaryAndPictures \
  FrameStreamClassifier\.TheFreeSpaceEvidenceIsWhatFindsMostMovers \
  RosBag\.APointCloud2BagMadeFromASequenceMapsLikeTheSequence
test-sanitize: deps
	cmake -S . -B $(SANITIZE_BUILD) -DCMAKE_BUILD_TYPE=RelWithDebInfo $(LINKER_FLAGS) \
	  "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=$(SANITIZE_FLAGS)" "-DCMAKE_C_FLAGS_RELWITHDEBINFO=$(SANITIZE_FLAGS)" \
	  -DLANDSCAPE_SANITIZE=ON -DLANDSCAPE_BUILD_BENCHMARKS=OFF -DLANDSCAPE_BUILD_PYTHON=OFF
	cmake --build $(SANITIZE_BUILD) -j $(JOBS)
	cd $(SANITIZE_BUILD) && ASAN_OPTIONS=detect_leaks=1:abort_on_error=1:detect_odr_violation=0 \
	  UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 LSAN_OPTIONS=suppressions=$(CURDIR)/tests/lsan.supp \
	  ctest --output-on-failure -j $(JOBS) -E '^($(subst $(space),|,$(strip $(SANITIZE_SKIP))))$$'

# libFuzzer targets of every reader and of the classify/slam pipeline (clang; the library built
# with the sanitizers and libFuzzer's coverage, and only what the targets link). Each target runs
# FUZZ_SECONDS on seeds from the shared data (exploration), or, with FUZZ_RUNS, exactly that many
# inputs from a fixed seed (the pipeline FUZZ_PIPELINE_RUNS: 20-50 inputs/s against hundreds for
# a reader).
FUZZ_BUILD ?= build-fuzz
FUZZ_SECONDS ?= 60
FUZZ_RUNS ?=
FUZZ_PIPELINE_RUNS ?= $(FUZZ_RUNS)
fuzz: deps
	CC=clang CXX=clang++ cmake -S . -B $(FUZZ_BUILD) -DCMAKE_BUILD_TYPE=RelWithDebInfo $(LINKER_FLAGS) \
	  "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=$(SANITIZE_FLAGS)" "-DCMAKE_C_FLAGS_RELWITHDEBINFO=$(SANITIZE_FLAGS)" \
	  -DLANDSCAPE_SANITIZE=ON -DLANDSCAPE_FUZZ=ON -DLANDSCAPE_BUILD_TESTS=OFF -DLANDSCAPE_BUILD_BENCHMARKS=OFF \
	  -DLANDSCAPE_BUILD_PYTHON=OFF
	cmake --build $(FUZZ_BUILD) -j $(JOBS) --target landscape_fuzz
	FUZZ_PIPELINE_RUNS=$(FUZZ_PIPELINE_RUNS) scripts/fuzz $(FUZZ_BUILD) $(FUZZ_SECONDS) $(FUZZ_RUNS)

# Issue #21's hostile inputs against the CLI: exit code, time, peak memory, leftovers, one row each.
hostile-inputs: build
	scripts/hostile-inputs $(BUILD)

demo: build
	$(BUILD)/bin/landscape info $(SAMPLE)
	$(BUILD)/bin/landscape slam $(SAMPLE) --out $(DEMO_OUT)/slam
	$(BUILD)/bin/landscape eval traj $(DEMO_OUT)/slam/trajectory.tum data/sample/sample.tum
	$(BUILD)/bin/landscape eval labels $(DEMO_OUT)/slam/labels.csv data/sample/sample.labels.csv
	$(BUILD)/bin/landscape eval map $(DEMO_OUT)/slam/map.yaml data/sample/sample.map.yaml --align
	$(BUILD)/bin/landscape classify $(SAMPLE) --out $(DEMO_OUT)/labels.csv --png $(DEMO_OUT)/scans > /dev/null
	@echo
	@echo "demo outputs (landscape slam on the bundled simulated sample, evaluated against its truth above):"
	@echo "  the map picture:  $(DEMO_OUT)/slam/map.png (occupied black, free white, path blue, removed people red)"
	@echo "  OctoMap:          $(DEMO_OUT)/slam/map.bt;  2D map_server map: $(DEMO_OUT)/slam/map.pgm + map.yaml"
	@echo "  trajectory (TUM): $(DEMO_OUT)/slam/trajectory.tum;  labels: $(DEMO_OUT)/slam/labels.csv"
	@echo "  static points:    $(DEMO_OUT)/slam/static_points.pcd;  run summary: $(DEMO_OUT)/slam/summary.json"
	@echo "  scans with people: $(DEMO_OUT)/scans/scan_N.png (static green, dynamic red)"

results: build
	scripts/results

# The real-data table (docs/results-real.md): Freiburg benchmark, carmen-corrected with drift
# (three seeds), CMU logs and loop5; filter against --no-filter. About 45 minutes.
results-real: build
	scripts/results-real

# Cost against log length (docs/scaling.md): slam on intel-corrected x1, x3, x10. About 25 minutes.
scaling: build
	scripts/scaling > docs/scaling.md.tmp && mv docs/scaling.md.tmp docs/scaling.md

clean:
	rm -rf $(BUILD)
