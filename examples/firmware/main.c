/* A minimal bare-metal-style integration of a generated controller (Cortex-M4).
 *
 * Generate the controller, then build this file against it:
 *
 *   dcarc-gen generate linear_motor -o gen --precision single
 *   arm-none-eabi-gcc -mcpu=cortex-m4 -mthumb -mfloat-abi=hard -mfpu=fpv4-sp-d16 -Os \
 *       -std=c99 -Igen/linear_motor main.c gen/linear_motor/dcarc_linear_motor.c \
 *       gen/linear_motor/dcarc_linear_motor__kernel.c -lm --specs=nosys.specs -o firmware.elf
 *
 * No OS: a periodic timer interrupt (here the SysTick handler, configured for the
 * controller's sample time) reads the sensors, calls step and writes the actuator.
 * The board-specific parts are stubs marked BOARD. */
#include <stdint.h>

#include "dcarc_linear_motor.h"

/* BOARD: replace with the encoder / ADC reads and the PWM / DAC write of your drive. */
static volatile dcarc_real g_position, g_velocity;
static volatile dcarc_real g_command;
static volatile uint32_t g_faults;

static void read_sensors(dcarc_real x[DCARC_LINEAR_MOTOR_NX])
{
    x[0] = g_position;
    x[1] = g_velocity;
}

static void write_actuator(dcarc_real u) { g_command = u; }

static dcarc_linear_motor_state g_ctrl;   /* all controller memory: no heap */
static volatile uint32_t g_tick;          /* sample counter: t = k*T without drift */

/* BOARD: SysTick (or a timer) set to fire every DCARC_LINEAR_MOTOR_SAMPLE_TIME seconds. */
void SysTick_Handler(void)
{
    dcarc_real x[DCARC_LINEAR_MOTOR_NX], yd[DCARC_LINEAR_MOTOR_NYD], u;
    /* float32 time stamps lose resolution over long runs: wrap t with the reference's
     * period (here 2 s) so that y_d(t) keeps its accuracy forever */
    const uint32_t period = (uint32_t)(2.0f / DCARC_LINEAR_MOTOR_SAMPLE_TIME + 0.5f);
    const dcarc_real t = (dcarc_real)(g_tick % period) * DCARC_LINEAR_MOTOR_SAMPLE_TIME;
    read_sensors(x);
    dcarc_linear_motor_reference(t, yd);
    if (dcarc_linear_motor_step(&g_ctrl, t, x, yd, &u) != DCARC_LINEAR_MOTOR_OK) {
        g_faults++;   /* a sensor fault: u is the documented safe value, state unchanged */
    }
    write_actuator(u);
    g_tick++;
}

int main(void)
{
    dcarc_real x0[DCARC_LINEAR_MOTOR_NX], yd0[DCARC_LINEAR_MOTOR_NYD];
    read_sensors(x0);
    dcarc_linear_motor_reference(0.0f, yd0);
    if (dcarc_linear_motor_init(&g_ctrl, x0, yd0) != DCARC_LINEAR_MOTOR_OK) {
        for (;;) { }   /* BOARD: report the fault */
    }
    /* BOARD: start the timer here. */
    for (;;) {
        /* the control runs in the interrupt; the main loop can sleep (wfi) */
    }
}
