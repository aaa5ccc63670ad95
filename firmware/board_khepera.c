/* The Khepera board: board.h over the K-Team Khepera BIOS (<sys/kos.h>).
 *
 * It cannot run here; it compiles warning-free for -mcpu=cpu32 against the
 * BIOS declarations (firmware/bios/sys/kos.h stands in for K-Team's header).
 * Where each call comes from (public programs found with the code search;
 * K-Team's BIOS manual itself was not in the searchable corpora):
 *
 *  - com_reset, var_reset, sens_reset, str_reset, mot_reset at the start of
 *    main, then install_task(name, stack, function): K-Team's template program
 *    ("Template File", K-TEAM Project Management) as used in a public Khepera
 *    neural-network program.  Confirmed: names, argument count, order.
 *  - sens_get_pointer() -> IRSENSOR *, readings in ->oProximitySensor[i]: the
 *    same program (it publishes the pointer with tim_define_association
 *    "IR sens").  Confirmed: names.  NOT confirmed: the field's width and the
 *    structure's layout (use K-Team's header), and the 0 .. 1023 range (that
 *    program's comment says "1020 seems to be max").
 *  - mot_new_speed_2m(a, b), speeds in Khepera units (8 mm/s, pulses per
 *    10 ms): used by several public programs.  NOT confirmed: the argument
 *    ORDER.  Two public programs pass the right wheel first
 *    (mot_new_speed_2m(v_right_wheel, v_left_wheel), and a "RIGHT, LEFT"
 *    comment), while the serial protocol's D command takes left, right.  This
 *    board passes left, right; define KHEPERA_RIGHT_FIRST to swap, and check
 *    on the robot with a slow turn before anything else.
 *  - mot_get_position(motor), motor 0 = left, 1 = right, in pulses (12 per mm),
 *    and mot_put_sensors_2m(0, 0) to zero both counters: a public Khepera II
 *    program (NRS odometer node).  Confirmed: names and arguments.  NOT
 *    confirmed: that 0 is the left motor.
 *  - tim_suspend_task(ms): public Khepera and Koala programs ("pauses for
 *    2 ms").  Confirmed: milliseconds.
 *  - tim_get_ticcount(): a public Khepera program that times its cycles with
 *    it.  NOT confirmed: the unit (that program treats it as milliseconds;
 *    this board does too).
 *
 *  - ser_reset() (the serial manager; it sets 9600 baud), ser_receive_byte()
 *    (the next byte received, or -1 when none is waiting) and
 *    ser_send_buffer(bytes, count): comm.c and main.c of the NRS Khepera II
 *    program (H. Rosano and M. Howard, Edinburgh, 2005), which reads its host
 *    with exactly this polling loop, and first drains the bytes left over from
 *    the S-record download ("rm_srec_junk").  Confirmed: names, arguments, the
 *    -1.  NOT confirmed: the return type of ser_send_buffer, the size of the
 *    BIOS's receive buffer (about 48 bytes arrive in a period at 9600 baud,
 *    and the board reads them each period), and the same calls on the first
 *    Khepera's BIOS (that program is for the Khepera II).
 *
 * The host link is hostlink.c's line protocol, the SIL board's own, at 9600
 * baud: `fuzzyc tether` is its host.  After draining the download's leftovers
 * the board reports BOARD_EVENT_READY; the host then sends the start pose,
 * settings and path, and answers a Replan (its event and the readings line
 * that follows) with a path.  A line the board
 * cannot take is dropped and reported (BOARD_EVENT_BAD_LINE); a Q line stops
 * the program with the motors off.  The controller trace is not sent: at
 * 9600 baud a line each 50 ms period would take the whole line.
 */
#include <sys/kos.h>

#include "board.h"
#include "hostlink.h"

static IRSENSOR *sensors;
static uint32 start;
static uint32 next;
static char sent[HOSTLINK_EVENT_LINE];
static int stop;                    /* the host sent Q */

static void send(int32_t length)
{
    (void)ser_send_buffer((uint8 *)sent, (uint32)length);
}

/* Read what the host sent until one command waits (the rest stays in the BIOS's buffer). */
static void receive(void)
{
    while ((hostlink_waiting() == 0) && (stop == 0)) {
        int32 byte = ser_receive_byte();
        int32_t status;
        if (byte == -1) {
            return;
        }
        status = hostlink_byte((char)byte);
        if ((status == HOSTLINK_OTHER) && (hostlink_letter() == 'Q')) {
            stop = 1;
        } else if ((status < 0) || (status == HOSTLINK_OTHER)) {
            send(hostlink_event(sent, (int32_t)sizeof sent, BOARD_EVENT_BAD_LINE, status, hostlink_letter(), 0u));
        } else {
            /* a command queued, or the line goes on */
        }
    }
}

void board_init(void)
{
    sensors = sens_get_pointer();
    (void)mot_put_sensors_2m(0, 0);
    hostlink_reset();
    while (ser_receive_byte() != -1) {
        /* what is left of the S-record download */
    }
    stop = 0;
    start = tim_get_ticcount();
    next = start;
    send(hostlink_event(sent, (int32_t)sizeof sent, BOARD_EVENT_READY, 0, 0, 0u));
}

int board_wait_period(void)
{
    uint32 now;
    receive();
    if (stop != 0) {
        (void)mot_new_speed_2m(0, 0);
        return 0;
    }
    now = tim_get_ticcount();
    next += BOARD_PERIOD_MS;
    if ((int32)(next - now) > 0) {
        tim_suspend_task(next - now);
    } else {
        next = now;     /* overran: start the next period now, without catching up */
    }
    return 1;
}

uint32_t board_ticks(void)
{
    return (uint32_t)(tim_get_ticcount() - start);
}

void board_read_ir(int16_t ir[BOARD_N_IR])
{
    int k;
    for (k = 0; k < BOARD_N_IR; ++k) {
        uint32 r = sensors->oProximitySensor[k];
        ir[k] = (int16_t)((r > 1023u) ? 1023u : r);
    }
}

void board_read_counters(int32_t pulses[2])
{
    pulses[0] = (int32_t)mot_get_position(0);
    pulses[1] = (int32_t)mot_get_position(1);
}

/* 1/100 units -> whole units, rounded half away from zero. */
static int32 units(int16_t centi)
{
    return centi < 0 ? -(int32)((-centi + 50) / 100) : (int32)((centi + 50) / 100);
}

void board_set_speeds(int16_t left, int16_t right)
{
#ifdef KHEPERA_RIGHT_FIRST
    (void)mot_new_speed_2m(units(right), units(left));
#else
    (void)mot_new_speed_2m(units(left), units(right));
#endif
}

int board_command(board_command_t *cmd)
{
    receive();
    return hostlink_command(cmd);
}

void board_report(int32_t event, int32_t x, int32_t y, uint32_t heading)
{
    send(hostlink_event(sent, (int32_t)sizeof sent, event, x, y, heading));
}

void board_report_readings(const int16_t ir[BOARD_N_IR])
{
    send(hostlink_readings(sent, (int32_t)sizeof sent, ir));
}

void board_report_side(int32_t length, int32_t turn, int32_t side_heading)
{
    send(hostlink_side(sent, (int32_t)sizeof sent, length, turn, side_heading));
}

/* The gripper turret: NOT driven from this board; board_grasp answers "not
 * held" (the program then leaves the object: tasks.py's grasp_failed) and
 * board_release does nothing.  Why, precisely:
 *  - Confirmed: what the turret has (K-Team, "Khepera Gripper User Manual"
 *    v2.1, 16 March 1999, contents page on manualzz.com: arm, gripper,
 *    resistivity sensor, object presence sensor) and how a PC drives it over
 *    the robot's serial line: T,1,E,<arm position>, T,1,D,<0 open | 1 closed>,
 *    T,1,G (optical barrier), T,1,F (resistivity), T,1,H,0|1 (cedar's
 *    GripperSerial.cpp and a second public KheperaInterface.cpp agree;
 *    fuzzyc/khepera/protocol.py).  fuzzyc drive uses those.
 *  - Those T commands are served by the BIOS's serial command mode to a host;
 *    an onboard program cannot send them to itself, and no BIOS call that
 *    forwards such a command to a turret was found.
 *  - The one BIOS call for a turret found in a public onboard program is
 *    var_put_extension(address, value), a byte written to the extension bus
 *    (ears_khepera2.c, Richard Reeve's Khepera II code, 2005, writes a sound
 *    turret's data and load registers at addresses 48 and 52).  The gripper
 *    turret's own bus addresses and register protocol are not in any public
 *    source read here, so writing them would be a guess that moves an arm.
 * With K-Team's gripper documentation for the bus (or a BIOS turret call),
 * board_grasp is: arm down, close, read the barrier, arm up; board_release:
 * arm down, open, arm up (khepera/gripper.py does that from the PC). */
int board_grasp(void)
{
    return 0;
}

void board_release(void)
{
}

void board_trace(const int16_t *in, int32_t n_in, const int16_t *out, int32_t n_out)
{
    (void)in;
    (void)n_in;
    (void)out;
    (void)n_out;
}

static char task_name[] = "fuzzyc robot program\r\n";

int main(void)
{
    com_reset();
    var_reset();
    sens_reset();
    str_reset();
    mot_reset();
    ser_reset();
    if (install_task(task_name, 800, program_run) == -1) {
        return 1;
    }
    return 0;
}
