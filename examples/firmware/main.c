/* A minimal bare-metal-style integration of a generated controller (Cortex-M4).
 *
 * Generate the controller from servo.yaml (beside this file), then build this file
 * against it:
 *
 *   dcarc-gen generate examples/firmware/servo.yaml -o gen --precision single
 *   arm-none-eabi-gcc -mcpu=cortex-m4 -mthumb -mfloat-abi=hard -mfpu=fpv4-sp-d16 -Os \
 *       -std=c99 -Igen/servo main.c gen/servo/dcarc_servo.c \
 *       gen/servo/dcarc_servo__kernel.c -lm --specs=nosys.specs -o firmware.elf
 *
 * No OS: a periodic timer interrupt (here the SysTick handler, configured for the
 * controller's sample time) reads the sensors, calls step_k and writes the actuator.
 * The board-specific parts are stubs marked BOARD.
 *
 * Time: the interrupt passes the sample count k, not a time stamp. servo.yaml declares
 * the period of its reference (1 s = DCARC_SERVO_PERIOD_SAMPLES samples), so step_k
 * evaluates y_d at the phase (k mod N)*T in integer arithmetic: exact for ever, in single
 * precision too. A float t would not be: its resolution grows with t (0.06 s after a
 * week) and t += T in float stops advancing at 2048 s. Do not wrap k yourself with
 * another period than the reference's (a wrap that is not a period replays the start of
 * the reference at every wrap); keep k in 64 bits (2^32 samples are 5 days at 10 kHz). */
#include <stdint.h>

#include "dcarc_servo.h"

/* BOARD: replace with the encoder / ADC reads and the PWM / DAC write of your drive. */
static volatile dcarc_real g_position, g_velocity;
static volatile dcarc_real g_command;
static volatile uint32_t g_faults;      /* samples refused (sensor faults) */
static volatile uint32_t g_unsafe;      /* samples outside the certified domain */

static void read_sensors(dcarc_real x[DCARC_SERVO_NX])
{
    x[0] = g_position;
    x[1] = g_velocity;
}

static void write_actuator(dcarc_real u) { g_command = u; }

static dcarc_servo_state g_ctrl;   /* all controller memory: no heap */
static uint64_t g_k;               /* samples since init: t = k*T without drift */

/* BOARD: SysTick (or a timer) set to fire every DCARC_SERVO_SAMPLE_TIME seconds. */
void SysTick_Handler(void)
{
    dcarc_real x[DCARC_SERVO_NX], u;
    read_sensors(x);
    if (dcarc_servo_step_k(&g_ctrl, g_k, x, &u) != DCARC_SERVO_OK) {
        /* a sensor fault: u is the safe value of the spec (safe_u: hold = the last good
         * command) and the controller state is unchanged */
        g_faults++;
    } else if (dcarc_servo_out_of_domain(&g_ctrl)) {
        /* the law ran, but x left the operating domain the guarantee holds on:
         * BOARD: report it, or bring the axis to a safe stop */
        g_unsafe++;
    }
    write_actuator(u);
    g_k++;
}

int main(void)
{
    dcarc_real x0[DCARC_SERVO_NX], yd0[DCARC_SERVO_NYD];
    read_sensors(x0);
    dcarc_servo_reference((dcarc_real)0, yd0);   /* k = 0 is t = 0 */
    if (dcarc_servo_init(&g_ctrl, x0, yd0) != DCARC_SERVO_OK) {
        for (;;) { }   /* BOARD: report the fault (NaN/Inf or implausible first reading) */
    }
    g_k = 0;
    /* BOARD: start the timer here. */
    for (;;) {
        /* the control runs in the interrupt; the main loop can sleep (wfi) */
    }
}
