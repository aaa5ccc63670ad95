/* The host link's line protocol (hostlink.h): parse the host's commands, format the robot's lines.
 *
 * Written without libc (no strtol, no printf): the khepera board links only
 * K-Team's BIOS, and a parser of our own gives the same answer on every
 * target.  strtol on the CPU32 saturates at 2^31 - 1, which turned a start
 * heading beyond half a turn into half a turn; here such values wrap.
 */
#include "hostlink.h"

/* The queued commands, oldest first, packed: kind, number of values, the values. */
#define LONGEST ((2 * BOARD_MAX_POINTS) + 1)     /* values in the longest command, a path */

static int32_t queue[HOSTLINK_WORDS];
static int32_t used;
static int32_t queued;

/* The values of a line being read, one character at a time. */
typedef struct {
    uint32_t v;         /* the value being read */
    int32_t digits;
    int32_t negative;
    int32_t n;          /* values complete */
    int32_t bad;        /* not an integer, or one out of 32 bits */
    int32_t overflow;   /* more than max values */
} numbers_t;

/* The command line being read (hostlink_byte). */
static struct {
    char letter;        /* the line's first character (kept after its end: hostlink_letter) */
    int32_t kind;       /* BOARD_CMD_NONE before its letter, -1 for a line that is not a command */
    int32_t length;     /* characters so far, letter included */
    int32_t max;        /* values it may have: the queue's room, at most a path's */
    numbers_t values;   /* read into the queue's free end */
} reading;

typedef struct {
    char *buf;
    int32_t size;
    int32_t n;
} writer_t;

static int is_end(char c)
{
    return (c == '\n') || (c == '\r') || (c == '\0');
}

static void numbers_start(numbers_t *p)
{
    p->v = 0u;
    p->digits = 0;
    p->negative = 0;
    p->n = 0;
    p->bad = 0;
    p->overflow = 0;
}

/* One character after a line's letter: a value is complete at a space or the line's end. */
static void numbers_char(numbers_t *p, char c, int32_t *out, int32_t max)
{
    if ((c >= '0') && (c <= '9')) {
        uint32_t d = (uint32_t)(unsigned char)c - (uint32_t)'0';
        if (p->v > ((0xFFFFFFFFu - d) / 10u)) {
            p->bad = 1;
        }
        p->v = (p->v * 10u) + d;
        ++p->digits;
    } else if ((c == '-') && (p->digits == 0) && (p->negative == 0)) {
        p->negative = 1;
    } else if ((c == ' ') || (is_end(c) != 0)) {
        if (p->digits > 0) {
            uint32_t v = p->v;
            if (p->n == max) {
                p->overflow = 1;
            } else if ((p->negative != 0) && (v > 0x80000000u)) {
                p->bad = 1;
            } else {
                if (p->negative != 0) {
                    v = 0u - v;
                }
                if (v <= 0x7FFFFFFFu) {
                    out[p->n] = (int32_t)v;
                } else {
                    uint32_t below = 0xFFFFFFFFu - v;      /* wraps: v - 2^32 = -below - 1 */
                    out[p->n] = -(int32_t)below - 1;
                }
                ++p->n;
            }
        } else if (p->negative != 0) {
            p->bad = 1;
        } else {
            /* spaces between values */
        }
        p->v = 0u;
        p->digits = 0;
        p->negative = 0;
    } else {
        p->bad = 1;
    }
}

void hostlink_reset(void)
{
    used = 0;
    queued = 0;
    reading.letter = '\0';
    reading.kind = BOARD_CMD_NONE;
    reading.length = 0;
}

int32_t hostlink_numbers(const char *line, int32_t *out, int32_t max)
{
    numbers_t p;
    int32_t k = 1;
    numbers_start(&p);
    do {
        numbers_char(&p, line[k], out, max);
        ++k;
    } while (is_end(line[k - 1]) == 0);
    return ((p.bad != 0) || (p.overflow != 0)) ? HOSTLINK_BAD_LINE : p.n;
}

static int32_t command_kind(char letter)
{
    switch (letter) {
    case 'P': return BOARD_CMD_POSE;
    case 'C': return BOARD_CMD_CONFIG;
    case 'W': return BOARD_CMD_PATH;
    case 'M': return BOARD_CMD_MODE;
    case 'D': return BOARD_CMD_DROP;
    case 'X': return BOARD_CMD_EXPLORE;
    default: return -1;
    }
}

/* The values each command takes (a path: its count, then two per point). */
static int32_t check(int32_t kind, const int32_t *v, int32_t n)
{
    static const int32_t expected[] = { 0, 3, 0, 4, 1, 2, 20 };     /* by enum board_command_kind */
    if (kind == BOARD_CMD_PATH) {
        return ((n < 1) || (v[0] < 1) || (v[0] > BOARD_MAX_POINTS) || (n != (1 + (2 * v[0]))))
            ? HOSTLINK_BAD_PATH : HOSTLINK_QUEUED;
    }
    return (n == expected[kind]) ? HOSTLINK_QUEUED : HOSTLINK_BAD_COUNT;
}

/* Where the line's values go: the queue's free end, after the two words of its head.  With no
   room (max 0) nothing is written, and the pointer stays inside the queue. */
static int32_t *free_end(void)
{
    return (reading.max > 0) ? &queue[used + 2] : queue;
}

/* The line read so far ends: queue its command, or say why not. */
static int32_t line_end(void)
{
    int32_t status;
    if (reading.kind < 0) {
        status = HOSTLINK_OTHER;
    } else if (reading.length >= (HOSTLINK_LINE - 1)) {
        status = HOSTLINK_TOO_LONG;
    } else if (reading.values.bad != 0) {
        status = HOSTLINK_BAD_LINE;
    } else if (reading.values.overflow != 0) {
        status = (reading.max < LONGEST) ? HOSTLINK_FULL
            : ((reading.kind == BOARD_CMD_PATH) ? HOSTLINK_BAD_PATH : HOSTLINK_BAD_COUNT);
    } else {
        status = check(reading.kind, free_end(), reading.values.n);
    }
    if (status == HOSTLINK_QUEUED) {
        queue[used] = reading.kind;
        queue[used + 1] = reading.values.n;
        used += 2 + reading.values.n;
        ++queued;
    }
    reading.kind = BOARD_CMD_NONE;
    reading.length = 0;
    return status;
}

int32_t hostlink_byte(char c)
{
    if (is_end(c) != 0) {
        if (reading.length == 0) {
            return HOSTLINK_MORE;
        }
        if (reading.kind > 0) {
            numbers_char(&reading.values, c, free_end(), reading.max);     /* the last value */
        }
        return line_end();
    }
    if (reading.length == 0) {
        int32_t room = HOSTLINK_WORDS - used - 2;
        reading.letter = c;
        reading.kind = command_kind(c);
        reading.max = (room < 0) ? 0 : ((room < LONGEST) ? room : LONGEST);
        numbers_start(&reading.values);
    } else if (reading.kind > 0) {
        numbers_char(&reading.values, c, free_end(), reading.max);
    } else {
        /* not a command: the board reads it itself */
    }
    if (reading.length < (HOSTLINK_LINE - 1)) {
        ++reading.length;
    }
    return HOSTLINK_MORE;
}

int32_t hostlink_line(const char *line)
{
    int32_t k = 0;
    int32_t status;
    reading.length = 0;
    do {
        status = hostlink_byte(line[k]);
        ++k;
    } while ((status == HOSTLINK_MORE) && (is_end(line[k - 1]) == 0));
    return status;
}

char hostlink_letter(void)
{
    return reading.letter;
}

int32_t hostlink_waiting(void)
{
    return queued;
}

int hostlink_command(board_command_t *cmd)
{
    int32_t n;
    int32_t first = 0;      /* a path's values start after its count */
    int32_t k;
    if (queued == 0) {
        return 0;
    }
    cmd->kind = queue[0];
    n = queue[1];
    cmd->count = 0;
    if (cmd->kind == BOARD_CMD_PATH) {
        cmd->count = queue[2];
        first = 1;
    }
    for (k = first; k < n; ++k) {
        cmd->value[k - first] = queue[2 + k];
    }
    used -= 2 + n;
    for (k = 0; k < used; ++k) {
        queue[k] = queue[k + 2 + n];
    }
    --queued;
    return 1;
}

/* Room is kept for the newline and a terminating '\0'. */
static void put_char(writer_t *w, char c)
{
    if (w->n < (w->size - 2)) {
        w->buf[w->n] = c;
        ++w->n;
    }
}

static void put_unsigned(writer_t *w, uint32_t value)
{
    static const char decimal[] = "0123456789";
    char digits[10];
    uint32_t v = value;
    int k = 0;
    do {
        digits[k] = decimal[v % 10u];
        ++k;
        v /= 10u;
    } while (v != 0u);
    while (k > 0) {
        --k;
        put_char(w, digits[k]);
    }
}

static void put_signed(writer_t *w, int32_t v)
{
    put_char(w, ' ');
    if (v < 0) {
        put_char(w, '-');
        put_unsigned(w, (uint32_t)(-(v + 1)) + 1u);
    } else {
        put_unsigned(w, (uint32_t)v);
    }
}

static int32_t end(writer_t *w)
{
    w->buf[w->n] = '\n';
    ++w->n;
    w->buf[w->n] = '\0';
    return w->n;
}

static writer_t start(char *buf, int32_t size, char letter)
{
    writer_t w;
    w.buf = buf;
    w.size = size;
    w.n = 0;
    put_char(&w, letter);
    return w;
}

int32_t hostlink_event(char *buf, int32_t size, int32_t event, int32_t x, int32_t y, uint32_t heading)
{
    writer_t w = start(buf, size, 'E');
    put_signed(&w, event);
    put_signed(&w, x);
    put_signed(&w, y);
    put_char(&w, ' ');
    put_unsigned(&w, heading);
    return end(&w);
}

int32_t hostlink_side(char *buf, int32_t size, int32_t length, int32_t turn, int32_t side_heading)
{
    writer_t w = start(buf, size, 'E');
    put_signed(&w, BOARD_EVENT_SIDE);
    put_signed(&w, length);
    put_signed(&w, turn);
    put_signed(&w, side_heading);
    return end(&w);
}

int32_t hostlink_speeds(char *buf, int32_t size, int16_t left, int16_t right)
{
    writer_t w = start(buf, size, 'V');
    put_signed(&w, left);
    put_signed(&w, right);
    return end(&w);
}

int32_t hostlink_readings(char *buf, int32_t size, const int16_t ir[BOARD_N_IR])
{
    int32_t k;
    writer_t w = start(buf, size, 'I');
    for (k = 0; k < BOARD_N_IR; ++k) {
        put_signed(&w, ir[k]);
    }
    return end(&w);
}

int32_t hostlink_trace(char *buf, int32_t size, const int16_t *in, int32_t n_in, const int16_t *out,
                       int32_t n_out)
{
    int32_t k;
    writer_t w = start(buf, size, 'O');
    put_signed(&w, n_in);
    for (k = 0; k < n_in; ++k) {
        put_signed(&w, in[k]);
    }
    put_signed(&w, n_out);
    for (k = 0; k < n_out; ++k) {
        put_signed(&w, out[k]);
    }
    return end(&w);
}
