# generated from templates/Makefile.j2 by dcarc-gen 0.1.0, spec sha256 f7c5c17915860109733bcdbced93dd5e0c31b20b0b50000b067667ff43074891; do not edit
# Builds the static and the shared library of this controller.
#   make            -> libdcarc_pendulum_actuator.a and libdcarc_pendulum_actuator.so
#   make CC=arm-none-eabi-gcc CFLAGS="-mcpu=cortex-m4 -mthumb -O2" libdcarc_pendulum_actuator.a
CC ?= cc
AR ?= ar
CFLAGS ?= -O2
WARN = -std=c99 -Wall -Wextra -pedantic
SRCS = dcarc_pendulum_actuator.c
OBJS = $(SRCS:.c=.o)

.PHONY: all clean

all: libdcarc_pendulum_actuator.a libdcarc_pendulum_actuator.so

%.o: %.c dcarc_pendulum_actuator.h dcarc_pendulum_actuator__kernel.h
	$(CC) $(WARN) $(CFLAGS) -fPIC -c $< -o $@

libdcarc_pendulum_actuator.a: $(OBJS)
	$(AR) rcs $@ $(OBJS)

libdcarc_pendulum_actuator.so: $(OBJS)
	$(CC) -shared -o $@ $(OBJS) -lm

clean:
	rm -f $(OBJS) libdcarc_pendulum_actuator.a libdcarc_pendulum_actuator.so
