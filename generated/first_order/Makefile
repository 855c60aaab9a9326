# generated from templates/Makefile.j2 by dcarc-gen 0.1.0, spec sha256 48fe2912d379d3268750ef61d8c5617ac198ae6d86456e365bbdb351bf19c80b; do not edit
# Builds the static and the shared library of this controller.
#   make            -> libdcarc_first_order.a and libdcarc_first_order.so
#   make CC=arm-none-eabi-gcc CFLAGS="-mcpu=cortex-m4 -mthumb -O2" libdcarc_first_order.a
CC ?= cc
AR ?= ar
CFLAGS ?= -O2
WARN = -std=c99 -Wall -Wextra -pedantic
SRCS = dcarc_first_order.c
OBJS = $(SRCS:.c=.o)

.PHONY: all clean

all: libdcarc_first_order.a libdcarc_first_order.so

%.o: %.c dcarc_first_order.h dcarc_first_order__kernel.h
	$(CC) $(WARN) $(CFLAGS) -fPIC -c $< -o $@

libdcarc_first_order.a: $(OBJS)
	$(AR) rcs $@ $(OBJS)

libdcarc_first_order.so: $(OBJS)
	$(CC) -shared -o $@ $(OBJS) -lm

clean:
	rm -f $(OBJS) libdcarc_first_order.a libdcarc_first_order.so
