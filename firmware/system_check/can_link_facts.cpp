#include "firmware/system_check/can_link_facts.hpp"

#include <linux/can/netlink.h>
#include <linux/if_arp.h>
#include <linux/if.h>
#include <netlink/errno.h>
#include <netlink/netlink.h>
#include <netlink/route/link.h>
#include <netlink/route/link/can.h>

#include <memory>

namespace ema::firmware::system_check {
namespace {

struct SocketFree {
  void operator()(nl_sock* s) const { nl_socket_free(s); }
};
struct LinkPut {
  void operator()(rtnl_link* l) const { rtnl_link_put(l); }
};

void read_can_info(rtnl_link* link, CanLinkFacts& f) {
  f.has_can_info = true;
  rtnl_link_can_state(link, &f.state);
  rtnl_link_can_get_bitrate(link, &f.bitrate_bps);
  rtnl_link_can_get_restart_ms(link, &f.restart_ms);
  rtnl_link_can_get_ctrlmode(link, &f.ctrlmode);
  can_bittiming data{};
  if (rtnl_link_can_get_data_bittiming(link, &data) == 0) f.data_bitrate_bps = data.bitrate;
  can_berr_counter berr{};
  if (rtnl_link_can_berr(link, &berr) == 0) {
    f.berr_known = true;
    f.tx_errors = berr.txerr;
    f.rx_errors = berr.rxerr;
  }
}

}  // namespace

CanLinkFacts read_can_link(const std::string& name) {
  CanLinkFacts f;
  f.name = name;
  std::unique_ptr<nl_sock, SocketFree> sock(nl_socket_alloc());
  if (!sock) {
    f.error = "netlink: cannot allocate a socket";
    return f;
  }
  if (const int err = nl_connect(sock.get(), NETLINK_ROUTE); err < 0) {
    f.error = std::string("netlink: ") + nl_geterror(err);
    return f;
  }
  rtnl_link* raw = nullptr;
  const int err = rtnl_link_get_kernel(sock.get(), 0, name.c_str(), &raw);
  std::unique_ptr<rtnl_link, LinkPut> link(raw);
  if (err == -NLE_OBJ_NOTFOUND || err == -NLE_NODEV) return f;
  if (err < 0 || !link) {
    f.error = std::string("netlink: ") + nl_geterror(err);
    return f;
  }
  f.exists = true;
  const char* kind = rtnl_link_get_type(link.get());
  f.kind = kind ? kind : "";
  f.can_type = rtnl_link_get_arptype(link.get()) == ARPHRD_CAN;
  f.up = (rtnl_link_get_flags(link.get()) & IFF_UP) != 0;
  f.txqueuelen = rtnl_link_get_txqlen(link.get());
  if (rtnl_link_is_can(link.get())) read_can_info(link.get(), f);
  return f;
}

}  // namespace ema::firmware::system_check
