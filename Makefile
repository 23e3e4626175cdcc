# The two commands a newcomer needs: `make demo` and `make test`. Everything else is
# for developers. Each target runs the setup script first, so a fresh Debian 12
# machine needs nothing but this repository.
SHELL := /bin/bash
# Debian's python3 has catkin_pkg and rospkg; a pyenv python3 earlier on PATH has not.
export PATH := /usr/bin:/bin:/usr/sbin:/sbin:$(PATH)
export ROS_HOME ?= $(CURDIR)/build/ros_home

BUILD_DIR ?= build/ws
JOBS ?= 2
CMAKE_ARGS ?= -DPYTHON_EXECUTABLE=/usr/bin/python3 -DCMAKE_BUILD_TYPE=RelWithDebInfo

.PHONY: setup configure build test demo eval clean

setup:
	@./scripts/setup.sh

# catkin snapshots the devel space's environment at configure time (setup_cached.sh, the
# environment of every `run_tests` command) and adds only folders that exist: on a clean
# clone the generated Python messages' folder does not exist yet, so create it first or
# the tests' scripts could not import the workspace's messages.
configure: setup
	@mkdir -p build $(BUILD_DIR)/devel/lib/python3/dist-packages && touch build/CATKIN_IGNORE
	@cmake -S . -B $(BUILD_DIR) $(CMAKE_ARGS) > build/configure.log 2>&1 || { cat build/configure.log; exit 1; }

build: configure
	@$(MAKE) --no-print-directory -C $(BUILD_DIR) -j$(JOBS)

# Every test: gtests of the ROS-free cores, rostests of the nodes. Ends with
# "N passed, M failed, K skipped" (the skipped ones named) and fails when anything failed.
test: build
	@./scripts/run_tests.sh $(BUILD_DIR)

# The stack on the virtual board: a simulated flight, recorded and summarised.
demo: build
	@./scripts/demo.sh $(BUILD_DIR)

# Accuracy on flights never seen (docs/eval.md): EVAL_SEEDS seeds (default 10), each a
# tool-made calibration and a flight with the shipped configuration; a benchmark, not in
# `make test`. Table to stdout and eval_output/eval.md, figures in eval_output/eval.json.
EVAL_SEEDS ?= 10
EVAL_SPEED ?= 2
eval: build
	@/usr/bin/python3 scripts/eval.py --build-dir $(BUILD_DIR) --seeds $(EVAL_SEEDS) --speed $(EVAL_SPEED)

# The portable core (orientation filters, altitude blend, frame encoder) built for the
# board's Cortex-M4F: prints code/data size, fails on heap/exception/RTTI/iostream use.
.PHONY: mcu-check
mcu-check: setup
	@./scripts/mcu_check.sh build/mcu_check

clean:
	rm -rf build demo_output bench_output

# Parsers and loaders under libFuzzer (clang, ASan + UBSan), FUZZ_SECONDS per target;
# fails on any crash, leak, timeout or sanitizer report (test/fuzz, issue 10).
FUZZ_SECONDS ?= 60
.PHONY: fuzz
fuzz: setup
	@FUZZ_SECONDS=$(FUZZ_SECONDS) ./scripts/fuzz.sh build/fuzz

# The ROS-free gtests under AddressSanitizer + UndefinedBehaviorSanitizer; ends with
# "N passed, M failed, K skipped" (test/sanitize).
.PHONY: test-sanitize
test-sanitize: setup
	@JOBS=$(JOBS) ./scripts/test_sanitize.sh build/sanitize

# ThreadSanitizer over the gtests that run threads (serial ports: a reader that reopens
# the port while commands are written) and over the driver, GPS bridge and ground station
# nodes (scripts/tsan_nodes.sh); "N passed, M failed, K skipped".
.PHONY: test-tsan
test-tsan: setup
	@SANITIZER=thread JOBS=$(JOBS) ./scripts/test_sanitize.sh build/tsan

# The portable cores on the board's Cortex-M4F: the bare-metal image of mcu/ run under
# QEMU (netduinoplus2) against the host build of the same sources in float; prints
# sizes, stack depth, instruction counts; fails on heap/exception/RTTI/iostream (issue 8).
.PHONY: mcu
mcu: setup
	@./scripts/mcu.sh build/mcu

# The long reliability rostests of test/long (issue 10): nothing lost over 10 minutes at
# 400 Hz, the 4 kHz load test, and the tests that still fail on a known bug (see
# test/README.md, "Reliability"). About 15 minutes; fails when any fails.
.PHONY: test-long
test-long: build
	@source $(BUILD_DIR)/devel/setup.bash && fail=0; \
	for t in test/long/*.test; do rostest imu_stack_tests $$(basename $$t) || fail=1; done; exit $$fail

# Speed (issue 11): Google Benchmark of the cores in a Release build into bench_output/
# (JSON, 3 repetitions), a table of the headline figures against the goals, then the
# node-level figures (latency, CPU, memory, offline throughput; BENCH_NODES=0 skips).
.PHONY: bench bench-nodes
bench: setup
	@./scripts/bench.sh build/bench

bench-nodes: setup
	@/usr/bin/python3 scripts/bench_nodes.py --build-dir build/bench --out bench_output/nodes.json

# The board's firmware (issue 19, firmware/): both images, sizes, no heap/exception/RTTI,
# stack depth and high-water mark, the loop's instruction count under QEMU -icount.
.PHONY: firmware firmware-test
firmware: setup
	@./firmware/scripts/firmware.sh build/firmware

# The emulated board end to end: QEMU + sensor_server + launch/board.launch (rostest).
firmware-test: build
	@source $(BUILD_DIR)/devel/setup.bash && rostest imu_stack_tests emulated_board.test
