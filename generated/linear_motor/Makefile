# generated from templates/Makefile.j2 by dcarc-gen 0.1.0, spec sha256 50a4d039eda8dd8ed74c6f69fff78ad2fab1d718d003552502ab84b7592aa7f8; do not edit
# Builds the static and the shared library of this controller.
#   make            -> libdcarc_linear_motor.a and libdcarc_linear_motor.so
#   make CC=arm-none-eabi-gcc CFLAGS="-mcpu=cortex-m4 -mthumb -O2" libdcarc_linear_motor.a
CC ?= cc
AR ?= ar
CFLAGS ?= -O2
WARN = -std=c99 -Wall -Wextra -pedantic
SRCS = dcarc_linear_motor.c
OBJS = $(SRCS:.c=.o)

.PHONY: all clean

all: libdcarc_linear_motor.a libdcarc_linear_motor.so

%.o: %.c dcarc_linear_motor.h dcarc_linear_motor__kernel.h
	$(CC) $(WARN) $(CFLAGS) -fPIC -c $< -o $@

libdcarc_linear_motor.a: $(OBJS)
	$(AR) rcs $@ $(OBJS)

libdcarc_linear_motor.so: $(OBJS)
	$(CC) -shared -o $@ $(OBJS) -lm

clean:
	rm -f $(OBJS) libdcarc_linear_motor.a libdcarc_linear_motor.so
