/*
 * checkpoint.c - the checkpoints' byte format (see checkpoint.h): the field
 * stream and the sections' header and trailer.  SHA-256 from OpenSSL's
 * libcrypto (linked for --bus-auth already).
 */
#include "checkpoint.h"

#include <inttypes.h>
#include <stdarg.h>
#include <stdio.h>
#include <string.h>

#include <openssl/evp.h>

#include "hyq_build_id.h"   /* HYQ_BUILD_ID, written by sim_bridge/sim.mk */

_Static_assert(sizeof(int) == 4, "ckpt_io_int stores int as 32 bits");
_Static_assert(sizeof(unsigned long) <= 8, "ckpt_io_ulong stores unsigned long as 64 bits");
_Static_assert(sizeof(float) == 4 && sizeof(double) == 8, "IEEE-754 binary32 / binary64 expected");

static const uint8_t MAGIC[CKPT_MAGIC_LEN] = "HYQCKPT";

const char *ckpt_build_id(void) { return HYQ_BUILD_ID " cc " __VERSION__; }

/* ------------------------------------------------------------ little-endian words */
static uint64_t get_le(const uint8_t *p, size_t w)
{
    uint64_t x = 0;
    for (size_t i = 0; i < w; i++)
        x |= (uint64_t)p[i] << (8 * i);
    return x;
}

static void put_le(uint8_t *p, size_t w, uint64_t x)
{
    for (size_t i = 0; i < w; i++)
        p[i] = (uint8_t)(x >> (8 * i));
}

/* On a little-endian host the format's bytes are the native ones: copied
 * whole (-DHOST_IS_LE=0 forces the byte-by-byte path, to compare the two). */
#ifndef HOST_IS_LE
#if defined(__BYTE_ORDER__) && __BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__
#define HOST_IS_LE 1
#else
#define HOST_IS_LE 0
#endif
#endif

/* A native unsigned word of w bytes (1, 4, 8) at p; floats are their bits. */
static uint64_t get_native(const uint8_t *p, size_t w)
{
    uint8_t b8 = 0;
    uint32_t b32 = 0;
    uint64_t b64 = 0;
    switch (w) {
    case 1: memcpy(&b8, p, 1); return b8;
    case 4: memcpy(&b32, p, 4); return b32;
    default: memcpy(&b64, p, 8); return b64;
    }
}

static void put_native(uint8_t *p, size_t w, uint64_t x)
{
    const uint8_t b8 = (uint8_t)x;
    const uint32_t b32 = (uint32_t)x;
    switch (w) {
    case 1: memcpy(p, &b8, 1); break;
    case 4: memcpy(p, &b32, 4); break;
    default: memcpy(p, &x, 8); break;
    }
}

/* ------------------------------------------------------------ the field stream */
static void io_init(ckpt_io_t *io, ckpt_io_mode_t mode)
{
    memset(io, 0, sizeof(*io));
    io->mode = mode;
}

void ckpt_io_size(ckpt_io_t *io) { io_init(io, CKPT_IO_SIZE); }

void ckpt_io_write(ckpt_io_t *io, uint8_t *buf, size_t len)
{
    io_init(io, CKPT_IO_WRITE);
    io->buf = buf;
    io->len = len;
}

void ckpt_io_read(ckpt_io_t *io, const uint8_t *buf, size_t len)
{
    io_init(io, CKPT_IO_READ);
    io->buf = (uint8_t *)buf;   /* READ never writes the payload */
    io->len = len;
}

int ckpt_io_hash_begin(ckpt_io_t *io)
{
    io_init(io, CKPT_IO_HASH);
    EVP_MD_CTX *ctx = EVP_MD_CTX_new();
    if (!ctx || EVP_DigestInit_ex(ctx, EVP_sha256(), NULL) != 1) {
        EVP_MD_CTX_free(ctx);
        return -1;
    }
    io->hash = ctx;
    return 0;
}

void ckpt_io_hash_end(ckpt_io_t *io, uint8_t digest[CKPT_DIGEST_LEN])
{
    unsigned n = 0;
    EVP_DigestFinal_ex(io->hash, digest, &n);
    EVP_MD_CTX_free(io->hash);
    io->hash = NULL;
}

/* n native words of w bytes at v, through the stream. */
static void io_words(ckpt_io_t *io, void *v, size_t w, size_t n)
{
    uint8_t *p = v;
    const size_t bytes = w * n;
    switch (io->mode) {
    case CKPT_IO_SIZE:
        io->pos += bytes;
        return;
    case CKPT_IO_HASH:
        if (HOST_IS_LE) {
            EVP_DigestUpdate(io->hash, p, bytes);
        } else {
            for (size_t i = 0; i < n; i++) {
                uint8_t le[8];
                put_le(le, w, get_native(p + i * w, w));
                EVP_DigestUpdate(io->hash, le, w);
            }
        }
        io->pos += bytes;
        return;
    case CKPT_IO_WRITE:
    case CKPT_IO_READ:
        if (io->overrun || bytes > io->len - io->pos) {
            io->overrun = 1;
            return;
        }
        if (HOST_IS_LE) {   /* the native words are the format's bytes already */
            if (io->mode == CKPT_IO_WRITE)
                memcpy(io->buf + io->pos, p, bytes);
            else
                memcpy(p, io->buf + io->pos, bytes);
            io->pos += bytes;
            return;
        }
        for (size_t i = 0; i < n; i++) {
            uint8_t *field = io->buf + io->pos + i * w;
            if (io->mode == CKPT_IO_WRITE)
                put_le(field, w, get_native(p + i * w, w));
            else
                put_native(p + i * w, w, get_le(field, w));
        }
        io->pos += bytes;
        return;
    }
}

void ckpt_io_u8(ckpt_io_t *io, uint8_t *v, size_t n) { io_words(io, v, 1, n); }
void ckpt_io_u32(ckpt_io_t *io, uint32_t *v, size_t n) { io_words(io, v, 4, n); }
void ckpt_io_i32(ckpt_io_t *io, int32_t *v, size_t n) { io_words(io, v, 4, n); }
void ckpt_io_u64(ckpt_io_t *io, uint64_t *v, size_t n) { io_words(io, v, 8, n); }
void ckpt_io_f32(ckpt_io_t *io, float *v, size_t n) { io_words(io, v, 4, n); }
void ckpt_io_f64(ckpt_io_t *io, double *v, size_t n) { io_words(io, v, 8, n); }
void ckpt_io_int(ckpt_io_t *io, int *v, size_t n) { io_words(io, v, 4, n); }

void ckpt_io_ulong(ckpt_io_t *io, unsigned long *v, size_t n)
{
    if (sizeof(unsigned long) == 8) {
        io_words(io, v, 8, n);
        return;
    }
    for (size_t i = 0; i < n; i++) {   /* ILP32 hosts: widened to the format's 64 bits */
        uint64_t x = v[i];
        io_words(io, &x, 8, 1);
        if (io->mode == CKPT_IO_READ)
            v[i] = (unsigned long)x;
    }
}

void ckpt_io_text(ckpt_io_t *io, const char *s, size_t n)
{
    if (io->mode != CKPT_IO_HASH)
        return;
    uint64_t len = n;
    io_words(io, &len, 8, 1);
    EVP_DigestUpdate(io->hash, s, n);
}

/* ------------------------------------------------------------ sections */
void ckpt_sha256(const void *data, size_t n, uint8_t digest[CKPT_DIGEST_LEN])
{
    unsigned len = 0;
    EVP_Digest(data, n, digest, &len, EVP_sha256(), NULL);
}

static void build_id_field(uint8_t field[CKPT_BUILD_ID_LEN])
{
    memset(field, 0, CKPT_BUILD_ID_LEN);
    const char *id = ckpt_build_id();
    const size_t n = strlen(id);
    memcpy(field, id, n < CKPT_BUILD_ID_LEN - 1 ? n : CKPT_BUILD_ID_LEN - 1);
}

void ckpt_seal(uint8_t *buf, uint32_t kind, const uint8_t identity[CKPT_DIGEST_LEN], size_t payload_len)
{
    memcpy(buf, MAGIC, CKPT_MAGIC_LEN);
    put_le(buf + CKPT_OFF_VERSION, 4, CKPT_FORMAT_VERSION);
    put_le(buf + CKPT_OFF_KIND, 4, kind);
    build_id_field(buf + CKPT_OFF_BUILD_ID);
    memcpy(buf + CKPT_OFF_IDENTITY, identity, CKPT_DIGEST_LEN);
    put_le(buf + CKPT_OFF_LENGTH, 8, payload_len);
    ckpt_sha256(buf, CKPT_HEADER_LEN + payload_len, buf + CKPT_HEADER_LEN + payload_len);
}

static const char *kind_name(uint32_t kind)
{
    switch (kind) {
    case CKPT_KIND_SIM: return "simulator";
    case CKPT_KIND_CTRL: return "controller";
    case CKPT_KIND_HAL: return "HAL backend";
    case CKPT_KIND_TRIAL: return "trial";
    default: return "unknown";
    }
}

static const char *identity_name(uint32_t kind)
{
    switch (kind) {
    case CKPT_KIND_SIM: return "robot model or world options";
    case CKPT_KIND_CTRL: return "controller configuration";
    case CKPT_KIND_HAL: return "HAL backend";
    default: return "program";
    }
}

int ckpt_refuse(char *err, size_t errlen, ckpt_error_t code, const char *fmt, ...)
{
    if (err && errlen) {
        va_list ap;
        va_start(ap, fmt);
        vsnprintf(err, errlen, fmt, ap);
        va_end(ap);
    }
    return -(int)code;
}

#define REFUSE(code, ...) return ckpt_refuse(err, errlen, (code), __VA_ARGS__)

int ckpt_open(const uint8_t *buf, size_t len, uint32_t kind, const uint8_t identity[CKPT_DIGEST_LEN],
              const uint8_t **payload, size_t *payload_len, char *err, size_t errlen)
{
    const size_t magic_seen = len < CKPT_MAGIC_LEN ? len : CKPT_MAGIC_LEN;
    if (!buf || memcmp(buf, MAGIC, magic_seen) != 0)
        REFUSE(CKPT_E_FOREIGN, "not a HyQ checkpoint (no HYQCKPT magic)");
    if (len < CKPT_HEADER_LEN + CKPT_TRAILER_LEN)
        REFUSE(CKPT_E_TRUNCATED, "checkpoint truncated: %zu bytes, less than its header and trailer (%d)", len,
               CKPT_HEADER_LEN + CKPT_TRAILER_LEN);
    const uint32_t version = (uint32_t)get_le(buf + CKPT_OFF_VERSION, 4);
    if (version != CKPT_FORMAT_VERSION)
        REFUSE(CKPT_E_VERSION, "checkpoint format version %" PRIu32 ", this build reads version %u", version,
               CKPT_FORMAT_VERSION);
    const uint32_t got = (uint32_t)get_le(buf + CKPT_OFF_KIND, 4);
    if (got != kind)
        REFUSE(CKPT_E_KIND, "a %s checkpoint where a %s one was expected", kind_name(got), kind_name(kind));
    const uint64_t plen = get_le(buf + CKPT_OFF_LENGTH, 8);
    const size_t room = len - CKPT_HEADER_LEN - CKPT_TRAILER_LEN;
    if (plen > room)
        REFUSE(CKPT_E_TRUNCATED, "checkpoint truncated: %zu bytes of %" PRIu64, len,
               plen + CKPT_HEADER_LEN + CKPT_TRAILER_LEN);
    if (plen < room)
        REFUSE(CKPT_E_FOREIGN, "%zu bytes after the end of the %s checkpoint", (size_t)(room - plen),
               kind_name(kind));
    uint8_t digest[CKPT_DIGEST_LEN];
    ckpt_sha256(buf, CKPT_HEADER_LEN + plen, digest);
    if (memcmp(digest, buf + CKPT_HEADER_LEN + plen, CKPT_DIGEST_LEN) != 0)
        REFUSE(CKPT_E_CORRUPT, "%s checkpoint damaged: its SHA-256 does not match", kind_name(kind));
    uint8_t build[CKPT_BUILD_ID_LEN];
    build_id_field(build);
    if (memcmp(build, buf + CKPT_OFF_BUILD_ID, CKPT_BUILD_ID_LEN) != 0) {
        char theirs[CKPT_BUILD_ID_LEN];   /* printable, for the one line */
        for (size_t i = 0; i < CKPT_BUILD_ID_LEN; i++) {
            const uint8_t c = buf[CKPT_OFF_BUILD_ID + i];
            theirs[i] = c == 0 || (c >= 0x20 && c < 0x7f) ? (char)c : '?';
        }
        theirs[CKPT_BUILD_ID_LEN - 1] = '\0';
        REFUSE(CKPT_E_BUILD, "%s checkpoint of build '%s', this is build '%s'", kind_name(kind), theirs,
               (const char *)build);
    }
    if (memcmp(identity, buf + CKPT_OFF_IDENTITY, CKPT_DIGEST_LEN) != 0)
        REFUSE(CKPT_E_IDENTITY, "the %s checkpoint is of another %s", kind_name(kind), identity_name(kind));
    *payload = buf + CKPT_HEADER_LEN;
    *payload_len = (size_t)plen;
    if (err && errlen)
        err[0] = '\0';
    return 0;
}

/* ------------------------------------------------------------ files of sections, small sections */
size_t ckpt_section_len_at(const uint8_t *buf, size_t len)
{
    if (!buf || len < CKPT_HEADER_LEN || memcmp(buf, MAGIC, CKPT_MAGIC_LEN) != 0)
        return 0;
    const uint64_t plen = get_le(buf + CKPT_OFF_LENGTH, 8);
    if (plen > SIZE_MAX - CKPT_HEADER_LEN - CKPT_TRAILER_LEN)
        return 0;
    return ckpt_section_size((size_t)plen);
}

size_t ckpt_save_visit(void *buf, size_t len, uint32_t kind, const uint8_t identity[CKPT_DIGEST_LEN],
                       ckpt_visit_t visit, void *state)
{
    ckpt_io_t io;
    ckpt_io_size(&io);
    visit(&io, state);
    const size_t plen = io.pos, need = ckpt_section_size(plen);
    if (!buf)
        return need;
    if (len < need)
        return 0;
    ckpt_io_write(&io, (uint8_t *)buf + CKPT_HEADER_LEN, plen);
    visit(&io, state);   /* WRITE reads only */
    ckpt_seal(buf, kind, identity, plen);
    return need;
}

int ckpt_restore_visit(const void *buf, size_t len, uint32_t kind, const uint8_t identity[CKPT_DIGEST_LEN],
                       ckpt_visit_t visit, void *state, char *err, size_t errlen)
{
    const uint8_t *payload;
    size_t plen;
    const int rc = ckpt_open(buf, len, kind, identity, &payload, &plen, err, errlen);
    if (rc != 0)
        return rc;
    ckpt_io_t io;
    ckpt_io_size(&io);
    visit(&io, state);
    if (io.pos != plen)
        REFUSE(CKPT_E_CORRUPT, "the %s checkpoint holds %zu bytes of state, this build's is %zu", kind_name(kind),
               plen, io.pos);
    ckpt_io_read(&io, payload, plen);
    visit(&io, state);
    return 0;
}
