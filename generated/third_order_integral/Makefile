# generated from templates/Makefile.j2 by dcarc-gen 0.1.0, spec sha256 609525d48754f896b4300a1dac5c0064dff8df1506af11f1a689f5093eba24c5; do not edit
# Builds the static and the shared library of this controller.
#   make            -> libdcarc_third_order_integral.a and libdcarc_third_order_integral.so
#   make CC=arm-none-eabi-gcc CFLAGS="-mcpu=cortex-m4 -mthumb -O2" libdcarc_third_order_integral.a
CC ?= cc
AR ?= ar
CFLAGS ?= -O2
WARN = -std=c99 -Wall -Wextra -pedantic
SRCS = dcarc_third_order_integral.c
OBJS = $(SRCS:.c=.o)

.PHONY: all clean

all: libdcarc_third_order_integral.a libdcarc_third_order_integral.so

%.o: %.c dcarc_third_order_integral.h dcarc_third_order_integral__kernel.h
	$(CC) $(WARN) $(CFLAGS) -fPIC -c $< -o $@

libdcarc_third_order_integral.a: $(OBJS)
	$(AR) rcs $@ $(OBJS)

libdcarc_third_order_integral.so: $(OBJS)
	$(CC) -shared -o $@ $(OBJS) -lm

clean:
	rm -f $(OBJS) libdcarc_third_order_integral.a libdcarc_third_order_integral.so
