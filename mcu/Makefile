# The Cortex-M4F image and its host reference, from the same sources.
# usage: make -C mcu OUT=<abs build dir> TRIAL=<BROAD .hdf5>   (scripts/mcu.sh calls it)
ROOT := $(abspath $(dir $(lastword $(MAKEFILE_LIST)))/..)
OUT ?= $(ROOT)/build/mcu/image
TRIAL ?= $(ROOT)/../shared/data/broad/21_undisturbed_fast_combined.hdf5
PY ?= /usr/bin/python3

INCLUDES := -I$(ROOT)/mcu -I$(ROOT)/imu_fusion/include -I$(ROOT)/baro_altitude/include \
            -I$(ROOT)/imu_board_driver/include
CORE_SRC := $(ROOT)/imu_board_driver/src/frame_encoder.cpp
COMMON_FLAGS := -std=c++17 -Wall -Wextra -fno-exceptions -fno-rtti -fno-threadsafe-statics \
                -fno-use-cxa-atexit

ARM_CXX := arm-none-eabi-g++
# -fno-math-errno: sqrtf becomes one vsqrt.f32 instead of a libm call that sets errno
# (nothing reads errno here; the result is the same correctly rounded square root).
ARM_FLAGS := -mcpu=cortex-m4 -mthumb -mfpu=fpv4-sp-d16 -mfloat-abi=hard -Os -g -fno-math-errno \
             -ffunction-sections -fdata-sections -fstack-usage -fcallgraph-info=su $(COMMON_FLAGS)
# No libstdc++ (this toolchain has none) and no syscall stubs: without _sbrk a stray
# malloc fails to link instead of pulling in a heap silently.
ARM_LDFLAGS := -T$(ROOT)/mcu/linker.ld -nostartfiles -nodefaultlibs -Wl,--gc-sections \
               -Wl,-Map=$(OUT)/image.map -Wl,--start-group -lm -lc -lgcc -Wl,--end-group
FW_SRC := $(ROOT)/mcu/startup.cpp $(ROOT)/mcu/semihosting.cpp $(ROOT)/mcu/firmware_main.cpp $(CORE_SRC)

HOST_CXX ?= g++
HOST_FLAGS := -O2 $(COMMON_FLAGS)

HEADERS := $(ROOT)/mcu/Makefile $(wildcard $(ROOT)/mcu/*.h $(ROOT)/imu_fusion/include/imu_fusion/orientation/*.h \
             $(ROOT)/baro_altitude/include/baro_altitude/*.h $(ROOT)/imu_board_driver/include/imu_board_driver/frame_encoder.h)

.PHONY: all
all: $(OUT)/image.elf $(OUT)/host_reference

$(OUT)/input.cpp: $(ROOT)/mcu/make_input.py $(TRIAL)
	@mkdir -p $(OUT)
	@$(PY) $(ROOT)/mcu/make_input.py $(TRIAL) $@

# One object per source, so that each gets its .su file next to it.
ARM_OBJS := $(patsubst %.cpp,$(OUT)/arm/%.o,$(notdir $(FW_SRC))) $(OUT)/arm/input.o
vpath %.cpp $(ROOT)/mcu $(ROOT)/imu_board_driver/src

$(OUT)/arm/%.o: %.cpp $(HEADERS)
	@mkdir -p $(OUT)/arm
	$(ARM_CXX) $(ARM_FLAGS) $(INCLUDES) -c $< -o $@

$(OUT)/arm/input.o: $(OUT)/input.cpp $(ROOT)/mcu/embedded_input.h
	@mkdir -p $(OUT)/arm
	$(ARM_CXX) $(ARM_FLAGS) $(INCLUDES) -c $< -o $@

$(OUT)/image.elf: $(ARM_OBJS) $(ROOT)/mcu/linker.ld
	$(ARM_CXX) $(ARM_FLAGS) $(ARM_OBJS) $(ARM_LDFLAGS) -o $@

$(OUT)/host_reference: $(ROOT)/mcu/host_main.cpp $(CORE_SRC) $(OUT)/input.cpp $(HEADERS)
	$(HOST_CXX) $(HOST_FLAGS) $(INCLUDES) $(ROOT)/mcu/host_main.cpp $(CORE_SRC) $(OUT)/input.cpp -o $@
