/* N libmodbus TCP clients (one thread each) reading 10 holding registers in a loop for S seconds.
 * Prints one line: clients, total reads, errors, reads/s. usage: modbus_load_client PORT CLIENTS SECONDS */
#include <errno.h>
#include <modbus/modbus.h>
#include <pthread.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

static int g_port;
static double g_seconds;
static atomic_long g_reads, g_errors;

static double now_s(void) {
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec + ts.tv_nsec * 1e-9;
}

static void* client(void* unused) {
    (void)unused;
    modbus_t* ctx = modbus_new_tcp("127.0.0.1", g_port);
    modbus_set_slave(ctx, 1);
    if (modbus_connect(ctx) != 0) {
        fprintf(stderr, "connect: %s\n", modbus_strerror(errno));
        atomic_fetch_add(&g_errors, 1);
        return NULL;
    }
    uint16_t regs[10];
    long reads = 0, errors = 0;
    const double end = now_s() + g_seconds;
    while (now_s() < end) {
        if (modbus_read_registers(ctx, 0, 10, regs) == 10) ++reads; else ++errors;
    }
    atomic_fetch_add(&g_reads, reads);
    atomic_fetch_add(&g_errors, errors);
    modbus_close(ctx);
    modbus_free(ctx);
    return NULL;
}

int main(int argc, char** argv) {
    if (argc != 4) return 2;
    g_port = atoi(argv[1]);
    const int n = atoi(argv[2]);
    g_seconds = atof(argv[3]);
    pthread_t threads[64];
    const double t0 = now_s();
    for (int i = 0; i < n && i < 64; ++i) pthread_create(&threads[i], NULL, client, NULL);
    for (int i = 0; i < n && i < 64; ++i) pthread_join(threads[i], NULL);
    const double elapsed = now_s() - t0;
    printf("%d %ld %ld %.0f\n", n, (long)g_reads, (long)g_errors, g_reads / elapsed);
    return 0;
}
