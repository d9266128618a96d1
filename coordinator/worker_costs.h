// What a worker's time went to besides tracing, from when its results arrived: a fixed cost to
// join (the bundle's transfer, the scene's parse, the world's build, the first deal) and a cost
// per tile (dealing, the result's trip, the worker's own turn). Together they let a user pick a
// tile size: small tiles pay the second more often, few workers pay the first less.
#pragma once

namespace rayfarm::coordinator {

class WorkerCosts {
public:
    // An accepted result, `sinceJoined` seconds after the worker's hello, that took
    // `tileSeconds` of one thread to render.
    void NoteResult(double sinceJoined, double tileSeconds);

    // From its hello to its first result, less that tile's rendering; -1 before any result.
    double JoinSeconds() const;
    // Thread seconds per tile not spent rendering, between its first result and its last, with
    // `threads` rendering at once; -1 before two results. For one thread exact; with more, the
    // tiles rendered alongside the first make it a little low (never below 0).
    double OverheadSecondsPerTile(int threads) const;

private:
    int results_ = 0;
    double firstArrival_ = 0;
    double lastArrival_ = 0;
    double firstTileSeconds_ = 0;
    double laterTileSeconds_ = 0;  // rendering of every result after the first
};

}  // namespace rayfarm::coordinator
