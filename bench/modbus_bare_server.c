/* The ceiling for libmodbus on this machine: a select() TCP server that only answers (after libmodbus's
 * tests/bandwidth-server-many-up.c). usage: modbus_bare_server PORT */
#include <errno.h>
#include <modbus/modbus.h>
#include <stdio.h>
#include <stdlib.h>
#include <sys/select.h>
#include <sys/socket.h>
#include <unistd.h>

int main(int argc, char** argv) {
    const int port = argc > 1 ? atoi(argv[1]) : 1502;
    modbus_t* ctx = modbus_new_tcp("127.0.0.1", port);
    modbus_mapping_t* map = modbus_mapping_new(16, 16, 128, 128);
    for (int i = 0; i < 128; ++i) map->tab_registers[i] = (uint16_t)i;
    const int server = modbus_tcp_listen(ctx, 32);
    if (server < 0) {
        fprintf(stderr, "listen: %s\n", modbus_strerror(errno));
        return 2;
    }
    fd_set all;
    FD_ZERO(&all);
    FD_SET(server, &all);
    int fdmax = server;
    uint8_t query[MODBUS_TCP_MAX_ADU_LENGTH];
    for (;;) {
        fd_set ready = all;
        if (select(fdmax + 1, &ready, NULL, NULL, NULL) == -1) return 1;
        for (int fd = 0; fd <= fdmax; ++fd) {
            if (!FD_ISSET(fd, &ready)) continue;
            if (fd == server) {
                const int c = accept(server, NULL, NULL);
                if (c < 0) continue;
                FD_SET(c, &all);
                if (c > fdmax) fdmax = c;
                continue;
            }
            modbus_set_socket(ctx, fd);
            const int rc = modbus_receive(ctx, query);
            if (rc > 0) {
                modbus_reply(ctx, query, rc, map);
            } else if (rc == -1) {
                close(fd);
                FD_CLR(fd, &all);
            }
        }
    }
}
