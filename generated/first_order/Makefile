# generated from templates/Makefile.j2 by dcarc-gen 0.1.0, spec sha256 54c7a7c797cd73a68bed6c8cd3abae8c4cae52cea98f023c2392118f4537d13b; do not edit
# Builds the static and the shared library of this controller.
#   make            -> libdcarc_first_order.a and libdcarc_first_order.so
#   make CC=arm-none-eabi-gcc CFLAGS="-mcpu=cortex-m4 -mthumb -O2" libdcarc_first_order.a
CC ?= cc
AR ?= ar
CFLAGS ?= -O2
WARN = -std=c99 -Wall -Wextra -pedantic
SRCS = dcarc_first_order.c dcarc_first_order_kernel.c
OBJS = $(SRCS:.c=.o)

.PHONY: all clean

all: libdcarc_first_order.a libdcarc_first_order.so

%.o: %.c dcarc_first_order.h dcarc_first_order_kernel.h
	$(CC) $(WARN) $(CFLAGS) -fPIC -c $< -o $@

libdcarc_first_order.a: $(OBJS)
	$(AR) rcs $@ $(OBJS)

libdcarc_first_order.so: $(OBJS)
	$(CC) -shared -o $@ $(OBJS) -lm

clean:
	rm -f $(OBJS) libdcarc_first_order.a libdcarc_first_order.so
