# The firmware's Cortex-M4F images from the same sources the host tests build:
#   board.elf     I2C1 on PB6/PB7 (the real board)
#   emulated.elf  the emulation link on USART2 (QEMU netduinoplus2 + sensor_server)
# usage: make -C firmware OUT=<abs dir> [FIRMWARE_DEFS="-DFIRMWARE_FILTER_DECOUPLED=1 ..."]
# (scripts/firmware.sh calls it; `make firmware` at the top).
ROOT := $(abspath $(dir $(lastword $(MAKEFILE_LIST)))/..)
OUT ?= $(ROOT)/build/firmware
FIRMWARE_DEFS ?=
# The emulated image's sample rate: QEMU 7.2's USART model takes one byte of the sensor
# server's response per round trip between its I/O thread and the sleeping core, and a
# step receives about 40 bytes (the accelerometer and gyroscope every step, the
# magnetometer's data-ready and data, the barometer in turn) and sends its requests and
# its D frame a byte per write, so a step costs 3..5 ms of wall time on a quiet machine
# and several times that when other jobs load the host's two cores: 25 Hz holds there
# with margin; the real board's image keeps the 400 Hz default. test/firmware/emulated_board.test
# reads the rate the image reports in its first L frame. A host that deschedules QEMU
# for a while leaves the loop behind: it catches up on up to 1 s (EMULATED_MAX_LAG_US).
EMULATED_RATE_HZ ?= 25
EMULATED_MAX_LAG_US ?= 1000000

INCLUDES := -I$(ROOT)/firmware/include -I$(ROOT)/firmware/stm32 -I$(ROOT)/imu_fusion/include \
            -I$(ROOT)/baro_altitude/include -I$(ROOT)/imu_board_driver/include
# The portable sources (also in CMakeLists.txt's imu_board_firmware_core) and the
# portable frame encoder of imu_board_driver.
CORE_SRC := $(addprefix $(ROOT)/firmware/src/,adxl345.cpp itg3200.cpp hmc5883l.cpp bmp085.cpp \
              emu_link.cpp emu_i2c_bus.cpp command_reader.cpp board_loop.cpp) \
            $(ROOT)/imu_board_driver/src/frame_encoder.cpp
STM32_SRC := $(addprefix $(ROOT)/firmware/stm32/,startup.cpp hw.cpp i2c1_bus.cpp main.cpp)

ARM_CXX := arm-none-eabi-g++
# As mcu/Makefile: hard float, no exceptions/RTTI, no libstdc++, no heap (no _sbrk).
ARM_FLAGS := -mcpu=cortex-m4 -mthumb -mfpu=fpv4-sp-d16 -mfloat-abi=hard -Os -g -fno-math-errno \
             -ffunction-sections -fdata-sections -fstack-usage -fcallgraph-info=su \
             -std=c++17 -Wall -Wextra -fno-exceptions -fno-rtti -fno-threadsafe-statics \
             -fno-use-cxa-atexit $(FIRMWARE_DEFS)
ARM_LDFLAGS := -T$(ROOT)/mcu/linker.ld -nostartfiles -nodefaultlibs -Wl,--gc-sections \
               -Wl,--start-group -lm -lc -lgcc -Wl,--end-group
HEADERS := $(ROOT)/firmware/Makefile $(wildcard $(ROOT)/firmware/include/firmware/*.h $(ROOT)/firmware/stm32/*.h \
             $(ROOT)/imu_fusion/include/imu_fusion/orientation/*.h $(ROOT)/baro_altitude/include/baro_altitude/*.h \
             $(ROOT)/imu_board_driver/include/imu_board_driver/frame_encoder.h)

vpath %.cpp $(ROOT)/firmware/src $(ROOT)/firmware/stm32 $(ROOT)/imu_board_driver/src
NAMES := $(notdir $(CORE_SRC) $(STM32_SRC))

.PHONY: all
all: $(OUT)/board.elf $(OUT)/emulated.elf

$(OUT)/board/%.o: %.cpp $(HEADERS)
	@mkdir -p $(OUT)/board
	$(ARM_CXX) $(ARM_FLAGS) -DFIRMWARE_EMULATED=0 -DFIRMWARE_TIMER_CLOCK_HZ=84000000 $(INCLUDES) -c $< -o $@

# QEMU's STM32F2xx timers count at 1 GHz whatever the RCC says; the emulated image's
# TIM2 prescaler is set for that, everything else is the board's code.
$(OUT)/emulated/%.o: %.cpp $(HEADERS)
	@mkdir -p $(OUT)/emulated
	$(ARM_CXX) $(ARM_FLAGS) -DFIRMWARE_EMULATED=1 -DFIRMWARE_TIMER_CLOCK_HZ=1000000000 \
	  -DFIRMWARE_IMU_RATE_HZ=$(EMULATED_RATE_HZ) -DFIRMWARE_LINK_TIMEOUT_US=50000 \
	  -DFIRMWARE_MAX_LAG_US=$(EMULATED_MAX_LAG_US) $(INCLUDES) -c $< -o $@

$(OUT)/%.elf: $(addprefix $(OUT)/%/,$(NAMES:.cpp=.o)) $(ROOT)/mcu/linker.ld
	$(ARM_CXX) $(ARM_FLAGS) $(filter %.o,$^) $(ARM_LDFLAGS) -Wl,-Map=$(OUT)/$*.map -o $@

.SECONDARY:
