/* The application: the fabric controller loads the constants and the
 * embedded input into L2, sends the network to the cluster as one task,
 * and prints
 *   outputs: <the network's raw int32 outputs>
 *   <the post nodes' lines, as wren run prints them (post.c)>
 *   layer <i> <name> cycles <n>      (n: wren_port_clock_name())
 * With WREN_DUMP defined, every layer's output follows its layer as
 *   dump <i> <name> <count>: <values>
 * or, with WREN_DUMP_HASH too (a slow console), as
 *   dump <i> <name> <count> fnv1a64 <16 hex digits>
 * of the values as int32 little-endian bytes (outside the counted interval). */
#include <stddef.h>
#include <string.h>

#include "pmsis.h"
#include "post.h"
#include "print.h"
#include "wren_net.h"
#include "wren_port.h"

typedef struct {
  struct pi_device* cluster;
  struct pi_device* ram;
  uint32_t l3_base;
  uint8_t* l2;
  wren_run_stats_t stats;
  int status;
} app_t;

#if !defined(WREN_LAYER_ONLY) || defined(WREN_DUMP)
/* A tensor to read element by element: in L2, or in the L3 image (row
 * bands), read through a small window by the FC or by cluster core 0 (a
 * view lives for one read of the tensor: L3 changes between layers). */
#define WINDOW_BYTES 256u
typedef struct {
  const uint8_t* base; /* L2: the tensor's first byte */
  int type;
  int in_l3, on_cluster;
  struct pi_device* ram;
  uint32_t l3; /* L3: the tensor's first byte */
  uint32_t window_at;
  uint8_t window[WINDOW_BYTES];
} tensor_view_t;

#if WREN_NUM_BANDS > 0
static uint8_t l3_byte(tensor_view_t* t, uint32_t offset) {
  const uint32_t address = t->l3 + offset, at = address - address % WINDOW_BYTES;
  if (at != t->window_at) {
    if (t->on_cluster) {
      pi_cl_ram_req_t req;
      pi_cl_ram_read(t->ram, at, t->window, WINDOW_BYTES, &req);
      pi_cl_ram_read_wait(&req);
    } else {
      pi_ram_read(t->ram, at, t->window, WINDOW_BYTES);
    }
    t->window_at = at;
  }
  return t->window[address - at];
}
#endif

static uint8_t byte_at(tensor_view_t* t, uint32_t offset) {
#if WREN_NUM_BANDS > 0
  if (t->in_l3) return l3_byte(t, offset);
#endif
  return t->base[offset];
}

static int32_t element(tensor_view_t* t, uint32_t i) {
  uint32_t v = 0;
  int b;
  if (t->type == WREN_U8) return byte_at(t, i);
  if (t->type == WREN_I8) return (int8_t)byte_at(t, i);
  for (b = 3; b >= 0; --b) v = (v << 8) | byte_at(t, 4 * i + (uint32_t)b); /* little-endian */
  return (int32_t)v;
}

static void tensor_view(tensor_view_t* t, const app_t* app, uint32_t offset, int type, int level,
                        int on_cluster) {
  t->base = app->l2 + offset, t->type = type;
  t->in_l3 = level == WREN_L3, t->on_cluster = on_cluster;
  t->ram = app->ram, t->l3 = app->l3_base + offset;
  t->window_at = 0xFFFFFFFFu;
}
#endif

#ifdef WREN_DUMP
#ifdef WREN_DUMP_HASH
static void write_values(tensor_view_t* t, uint32_t n) {
  static const char hex[] = "0123456789abcdef";
  uint64_t h = UINT64_C(14695981039346656037);
  char text[17];
  uint32_t i;
  int b;
  for (i = 0; i < n; ++i) {
    const uint32_t v = (uint32_t)element(t, i);
    for (b = 0; b < 4; ++b) h = (h ^ ((v >> (8 * b)) & 0xFFu)) * UINT64_C(1099511628211);
  }
  for (b = 0; b < 16; ++b) text[b] = hex[(h >> (60 - 4 * b)) & 0xFu];
  text[16] = '\0';
  wren_port_write(" fnv1a64 ");
  wren_port_write(text);
}
#else
static void write_values(tensor_view_t* t, uint32_t n) {
  uint32_t i;
  wren_port_write(":");
  for (i = 0; i < n; ++i) {
    wren_port_write(" ");
    wren_write_int(element(t, i));
  }
}
#endif

/* On cluster core 0, after the layer (its band stores complete). */
static void dump_layer(int li, const uint8_t* l2, void* arg) {
  const wren_layer_t* layer = &wren_layers[li];
  static tensor_view_t t;
  tensor_view(&t, (const app_t*)arg, layer->out_offset, layer->out_type, layer->out_level, 1);
  (void)l2;
  wren_port_write("dump ");
  wren_write_int(li);
  wren_port_write(" ");
  wren_port_write(layer->name);
  wren_port_write(" ");
  wren_write_int(layer->out_elements);
  write_values(&t, layer->out_elements);
  wren_port_write("\n");
}
#define WREN_HOOK dump_layer
#else
#define WREN_HOOK NULL
#endif

/* ---- the cluster task (core 0; it forks the team per tile) ------------- */

static void cluster_main(void* arg) {
  app_t* app = (app_t*)arg;
  uint8_t* l1 = (uint8_t*)pi_cl_l1_malloc(app->cluster, WREN_L1_BYTES);
  if (l1 == NULL) {
    app->status = 1;
    return;
  }
  wren_network_run(l1, app->l2, app->ram, app->l3_base, &app->stats, WREN_HOOK, app);
  pi_cl_l1_free(app->cluster, l1, WREN_L1_BYTES);
  app->status = 0;
}

static void fail(const char* what) {
  wren_port_write("error: ");
  wren_port_write(what);
  wren_port_write("\n");
  wren_port_exit(1);
}

#ifndef WREN_LAYER_ONLY
/* The network outputs, then the post nodes on them (a layer run alone has
 * neither, and its build links no post-node code: L2 is tight). */
static void print_outputs(const app_t* app) {
  static int32_t raw[WREN_OUTPUT_ELEMENTS];
  uint32_t i, k, n;
  wren_port_write("outputs:");
  for (i = 0, n = 0; i < WREN_NUM_OUTPUTS; ++i) {
    const wren_tensor_ref_t* o = &wren_outputs[i];
    static tensor_view_t t;
    tensor_view(&t, app, o->offset, o->type, o->level, 0);
    for (k = 0; k < o->elements; ++k, ++n) {
      raw[n] = element(&t, k);
      wren_port_write(" ");
      wren_write_int(raw[n]);
    }
  }
  wren_port_write("\n");
  wren_post_print(raw);
}
#endif

#ifdef WREN_GAP8
/* The GAP SDK starts the application through pmsis_kickoff. */
#define WREN_APP_MAIN app_main
#else
#define WREN_APP_MAIN main
#endif

int WREN_APP_MAIN(void) {
  static app_t app;
  struct pi_device cluster, ram;
  struct pi_cluster_conf conf;
  struct pi_cluster_task task;
  uint32_t i;
  uint64_t total = 0;
  pi_cluster_conf_init(&conf);
  conf.id = 0;
  pi_open_from_conf(&cluster, &conf);
  if (pi_cluster_open(&cluster)) fail("cannot open the cluster");
  app.cluster = &cluster;
  app.ram = &ram;
  app.l2 = (uint8_t*)pi_l2_malloc(WREN_L2_BYTES);
  if (app.l2 == NULL) fail("cannot allocate the L2 data area");
  if (wren_port_l3_open(&ram, WREN_L3_BYTES, &app.l3_base)) fail("cannot open the L3 RAM");
#if defined(WREN_PORT_LOADS_L2)
  if (wren_port_load_l2(app.l2, &ram, app.l3_base)) fail("cannot load the weights and the input");
#elif !defined(WREN_L2_PRELOADED)
  if (wren_load_constants(app.l2, &ram, app.l3_base)) fail("cannot load the weights");
#if WREN_INPUT_IN_L3
  pi_ram_write(&ram, app.l3_base + WREN_INPUT_OFFSET, (void*)wren_input, WREN_INPUT_BYTES);
#else
  memcpy(app.l2 + WREN_INPUT_OFFSET, wren_input, WREN_INPUT_BYTES);
#endif
#endif
  app.status = 1;
  pi_cluster_send_task_to_cl(&cluster, pi_cluster_task(&task, cluster_main, &app));
  if (app.status != 0) fail("cannot allocate the L1 tile area");

#ifdef WREN_LAYER_ONLY
  wren_port_write("note: layers run alone on the L2 contents before them (no network outputs)\n");
#else
  print_outputs(&app);
#endif
  for (i = WREN_LAYER_FIRST; i < WREN_LAYER_END; ++i) {
    wren_port_write("layer ");
    wren_write_int(i);
    wren_port_write(" ");
    wren_port_write(wren_layers[i].name);
    wren_port_write(" cycles ");
    wren_write_int((int64_t)app.stats.cycles[i]);
    wren_port_write("\n");
    total += app.stats.cycles[i];
  }
  wren_port_write("total cycles ");
  wren_write_int((int64_t)total);
  wren_port_write("\n");
  if (!WREN_INPUT_EMBEDDED) wren_port_write("note: no input embedded: the network ran on zeros\n");
  wren_port_write("clock: ");
  wren_port_write(wren_port_clock_name());
  wren_port_write("\n");
  pi_cluster_close(&cluster);
  wren_port_exit(0);
  return 0;
}

#ifdef WREN_GAP8
int main(void) {
  return pmsis_kickoff((void*)app_main);
}
#endif
