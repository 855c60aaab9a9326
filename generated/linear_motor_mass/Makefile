# generated from templates/Makefile.j2 by dcarc-gen 0.1.0, spec sha256 c6365a38e7053fb8255fd4bc41f4033d04c135a14b0f9d095ada2d064a7e2a83; do not edit
# Builds the static and the shared library of this controller.
#   make            -> libdcarc_linear_motor_mass.a and libdcarc_linear_motor_mass.so
#   make CC=arm-none-eabi-gcc CFLAGS="-mcpu=cortex-m4 -mthumb -O2" libdcarc_linear_motor_mass.a
CC ?= cc
AR ?= ar
CFLAGS ?= -O2
WARN = -std=c99 -Wall -Wextra -pedantic
SRCS = dcarc_linear_motor_mass.c
OBJS = $(SRCS:.c=.o)

.PHONY: all clean

all: libdcarc_linear_motor_mass.a libdcarc_linear_motor_mass.so

%.o: %.c dcarc_linear_motor_mass.h dcarc_linear_motor_mass__kernel.h
	$(CC) $(WARN) $(CFLAGS) -fPIC -c $< -o $@

libdcarc_linear_motor_mass.a: $(OBJS)
	$(AR) rcs $@ $(OBJS)

libdcarc_linear_motor_mass.so: $(OBJS)
	$(CC) -shared -o $@ $(OBJS) -lm

clean:
	rm -f $(OBJS) libdcarc_linear_motor_mass.a libdcarc_linear_motor_mass.so
