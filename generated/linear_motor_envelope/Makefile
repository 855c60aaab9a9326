# generated from templates/Makefile.j2 by dcarc-gen 0.1.0, spec sha256 1364d4f2b5ceabbea77f7e66912d3c6047a5d523886decc654168262921fd25e; do not edit
# Builds the static and the shared library of this controller.
#   make            -> libdcarc_linear_motor_envelope.a and libdcarc_linear_motor_envelope.so
#   make CC=arm-none-eabi-gcc CFLAGS="-mcpu=cortex-m4 -mthumb -O2" libdcarc_linear_motor_envelope.a
CC ?= cc
AR ?= ar
CFLAGS ?= -O2
WARN = -std=c99 -Wall -Wextra -pedantic
SRCS = dcarc_linear_motor_envelope.c dcarc_linear_motor_envelope__kernel.c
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
