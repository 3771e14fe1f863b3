#include "mavlink/connection.hpp"

namespace quadtrack::mavlink {

std::unique_ptr<Connection> Connection::open(const UdpEndpoint& endpoint, const ConnectionOptions& options, std::string* error) {
  if (!options.impairment.isValid(error)) return nullptr;
  std::unique_ptr<UdpLink> link = UdpLink::open(endpoint, error);
  if (!link) return nullptr;
  std::unique_ptr<TlogWriter> tlog;
  if (!options.tlog_path.empty()) {
    tlog = TlogWriter::open(options.tlog_path, error);
    if (!tlog) return nullptr;
  }
  return std::unique_ptr<Connection>(new Connection(std::move(link), std::move(tlog), options));
}

Connection::Connection(std::unique_ptr<UdpLink> link, std::unique_ptr<TlogWriter> tlog, const ConnectionOptions& options)
    : options_(options), link_(std::move(link)), tlog_(std::move(tlog)), parser_(catalog_) {
  // The two directions draw from different streams of the same seed.
  LinkImpairmentOptions out = options.impairment;
  LinkImpairmentOptions in = options.impairment;
  in.seed = options.impairment.seed * 2654435761u + 1;
  outgoing_ = LinkImpairment(out);
  incoming_ = LinkImpairment(in);
}

void Connection::log(std::span<const std::uint8_t> frame) {
  if (tlog_ && !tlog_->write(unixTimeMicroseconds(), frame)) ++log_failures_;
}

void Connection::sendFrame(std::vector<std::uint8_t> frame, double now_s) {
  log(frame);
  ++frames_sent_;
  outgoing_.push(std::move(frame), now_s);
  flushOutgoing(now_s);
}

void Connection::flushOutgoing(double now_s) {
  for (const std::vector<std::uint8_t>& datagram : outgoing_.due(now_s)) {
    if (!link_->send(datagram)) ++send_failures_;
  }
}

std::vector<Frame> Connection::poll(double now_s, double timeout_s) {
  flushOutgoing(now_s);
  for (std::vector<std::uint8_t> datagram = link_->receive(timeout_s); !datagram.empty(); datagram = link_->receive(0.0)) {
    incoming_.push(std::move(datagram), now_s);
  }
  std::vector<Frame> frames;
  for (const std::vector<std::uint8_t>& datagram : incoming_.due(now_s)) {
    for (Frame& frame : parser_.feed(datagram)) {
      // Logged as received, less a signature (not checked here, so not kept).
      FrameHeader header = frame.header;
      header.incompat_flags = static_cast<std::uint8_t>(header.incompat_flags & ~kIncompatSigned);
      if (tlog_) log(encodeFrame(header, frame.message_id, frame.payload, catalog_.find(frame.message_id)->crc_extra));
      frames.push_back(std::move(frame));
    }
  }
  return frames;
}

ConnectionStats Connection::stats() const {
  return {frames_sent_, send_failures_, log_failures_, parser_.stats(), outgoing_.stats(), incoming_.stats()};
}

}  // namespace quadtrack::mavlink
