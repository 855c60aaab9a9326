# generated from templates/Makefile.j2 by dcarc-gen 0.1.0, spec sha256 af164681d5c7edb583b9163a7721ae54cef08c355e3687c0bb5e18d63c12c56a; do not edit
# Builds the static and the shared library of this controller.
#   make            -> libdcarc_linear_motor_envelope.a and libdcarc_linear_motor_envelope.so
#   make CC=arm-none-eabi-gcc CFLAGS="-mcpu=cortex-m4 -mthumb -O2" libdcarc_linear_motor_envelope.a
CC ?= cc
AR ?= ar
CFLAGS ?= -O2
WARN = -std=c99 -Wall -Wextra -pedantic
SRCS = dcarc_linear_motor_envelope.c
OBJS = $(SRCS:.c=.o)

.PHONY: all clean

all: libdcarc_linear_motor_envelope.a libdcarc_linear_motor_envelope.so

%.o: %.c dcarc_linear_motor_envelope.h dcarc_linear_motor_envelope__kernel.h
	$(CC) $(WARN) $(CFLAGS) -fPIC -c $< -o $@

libdcarc_linear_motor_envelope.a: $(OBJS)
	$(AR) rcs $@ $(OBJS)

libdcarc_linear_motor_envelope.so: $(OBJS)
	$(CC) -shared -o $@ $(OBJS) -lm

clean:
	rm -f $(OBJS) libdcarc_linear_motor_envelope.a libdcarc_linear_motor_envelope.so
