# generated from templates/Makefile.j2 by dcarc-gen 0.1.0, spec sha256 10a61a30e81c113746c6b5e1e2893b7ae275d9cdf815b09f1e58f8d97a0a769b; do not edit
# Builds the static and the shared library of this controller.
#   make            -> libdcarc_linear_motor_force.a and libdcarc_linear_motor_force.so
#   make CC=arm-none-eabi-gcc CFLAGS="-mcpu=cortex-m4 -mthumb -O2" libdcarc_linear_motor_force.a
CC ?= cc
AR ?= ar
CFLAGS ?= -O2
WARN = -std=c99 -Wall -Wextra -pedantic
SRCS = dcarc_linear_motor_force.c
OBJS = $(SRCS:.c=.o)

.PHONY: all clean

all: libdcarc_linear_motor_force.a libdcarc_linear_motor_force.so

%.o: %.c dcarc_linear_motor_force.h dcarc_linear_motor_force__kernel.h
	$(CC) $(WARN) $(CFLAGS) -fPIC -c $< -o $@

libdcarc_linear_motor_force.a: $(OBJS)
	$(AR) rcs $@ $(OBJS)

libdcarc_linear_motor_force.so: $(OBJS)
	$(CC) -shared -o $@ $(OBJS) -lm

clean:
	rm -f $(OBJS) libdcarc_linear_motor_force.a libdcarc_linear_motor_force.so
