#include "engine/io/design.hpp"

#include <doctest/doctest.h>

#include "engine/core/error.hpp"
#include "engine/op/runner.hpp"
#include "ops/registry.hpp"

using namespace plushie;

namespace {

std::string error_of(const std::string& text) {
  try {
    parse_design(text);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

std::string replay_error(const std::string& text) {
  try {
    replay_design(parse_design(text), ops::default_registry(), {});
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

const char* kTriangle = R"("stroke": [[0,0],[4,0],[2,3]])";

}  // namespace

TEST_CASE("a well-formed design parses") {
  const Design d = parse_design(R"({"plushie": 1, "edge_length": 0.5, "ops": [{"op": "create", )" +
                                std::string(kTriangle) + "}]}");
  CHECK(d.edge_length == doctest::Approx(0.5));
  REQUIRE(d.ops.size() == 1);
  CHECK(d.ops[0]["op"] == "create");
}

TEST_CASE("malformed designs are refused with where and what") {
  CHECK(error_of("{\"plushie\": 1, \"ops\": [").find("malformed JSON") != std::string::npos);
  CHECK(error_of("{\"plushie\": 1, \"ops\": [{\"op\": \"create\", \"stroke\": [[0, NaN]]}]}").find("malformed JSON") !=
        std::string::npos);
  CHECK(error_of("[1, 2]") == "the design is not a JSON object");
  // A number too large for a double is a JSON error too, not a crash or an internal error.
  CHECK(error_of("{\"plushie\": 1, \"edge_length\": 1e400, \"ops\": []}").find("malformed JSON") != std::string::npos);
  CHECK(error_of("{\"ops\": []}").find("$.plushie: missing") == 0);
  CHECK(error_of("{\"plushie\": 2, \"ops\": []}").find("unsupported format version 2") != std::string::npos);
  CHECK(error_of("{\"plushie\": 1, \"ops\": [], \"colour\": 3}") ==
        "$.colour: unknown field (expected one of: plushie, edge_length, ops, print, textures)");
  CHECK(error_of("{\"plushie\": 1, \"ops\": {}}") == "$.ops: not a list");
  CHECK(error_of("{\"plushie\": 1, \"ops\": [3]}") == "$.ops[0]: not an object");
  CHECK(error_of("{\"plushie\": 1, \"ops\": [{\"stroke\": []}]}") == "$.ops[0].op: missing (the operation's name)");
  CHECK(error_of("{\"plushie\": 1, \"edge_length\": -1, \"ops\": []}").find("$.edge_length: -1 is outside") == 0);
  CHECK(error_of("{\"plushie\": 1, \"edge_length\": \"big\", \"ops\": []}") == "$.edge_length: not a number");
  // A key given twice would keep its last value without a word: refused, at any depth.
  CHECK(error_of(R"({"plushie": 1, "plushie": 2, "ops": []})") == R"(the field "plushie" is given twice in one object)");
  CHECK(error_of(R"({"plushie": 1, "ops": [{"op": "create", "op": "cut"}]})") ==
        R"(the field "op" is given twice in one object)");
  // The same key in two objects is fine.
  CHECK(error_of(R"({"plushie": 1, "ops": [{"op": "create"}, {"op": "create"}]})").empty());
}

TEST_CASE("the textures list names an image per patch, round-trips, and is refused with its path when malformed") {
  const std::string head = R"({"plushie": 1, "ops": [{"op": "create", )" + std::string(kTriangle) + "}], ";
  const Design d = parse_design(head + R"("textures": [{"patch": 1, "image": "a b/fleece.png"}, {"patch": 0, "image": "/x/dots.png"}]})");
  REQUIRE(d.textures.size() == 2);
  CHECK(d.textures.at(0) == "/x/dots.png");
  CHECK(d.textures.at(1) == "a b/fleece.png");
  const Design back = parse_design(design_text(d));
  CHECK(back.textures == d.textures);
  CHECK(back.ops == d.ops);
  CHECK(design_text(Design{0.0, d.ops, nullptr, {}}).find("textures") == std::string::npos);  // absent when none
  CHECK(error_of(head + R"("textures": {}})") == "$.textures: not a list");
  CHECK(error_of(head + R"("textures": [3]})") == "$.textures[0]: not an object");
  CHECK(error_of(head + R"("textures": [{"image": "a.png"}]})") == "$.textures[0].patch: missing or not a patch id");
  CHECK(error_of(head + R"("textures": [{"patch": 1.5, "image": "a.png"}]})") ==
        "$.textures[0].patch: missing or not a patch id");
  CHECK(error_of(head + R"("textures": [{"patch": -1, "image": "a.png"}]})").find("$.textures[0].patch: -1 is outside") == 0);
  CHECK(error_of(head + R"("textures": [{"patch": 0}]})") == "$.textures[0].image: missing or not a file name");
  CHECK(error_of(head + R"("textures": [{"patch": 0, "image": ""}]})").find("$.textures[0].image: empty") == 0);
  CHECK(error_of(head + R"("textures": [{"patch": 0, "image": "a\u0000b"}]})") == "$.textures[0].image: contains a NUL character");
  CHECK(error_of(head + R"("textures": [{"patch": 0, "image": "a.png", "scale": 2}]})").find("$.textures[0].scale: unknown field") == 0);
  CHECK(error_of(head + R"("textures": [{"patch": 0, "image": "a.png"}, {"patch": 0, "image": "b.png"}]})") ==
        "$.textures[1].patch: patch 0 has two images");
  // Replaying ignores the images: a design with textures gives the same model as without.
  const Replay with = replay_design(d, ops::default_registry(), {});
  const Replay without = replay_design(Design{0.0, d.ops, nullptr, {}}, ops::default_registry(), {});
  CHECK(with.model.mesh.x == without.model.mesh.x);
}

TEST_CASE("op fields are checked by the plugin, with the op's index") {
  CHECK(replay_error(R"({"plushie":1,"ops":[{"op":"explode"}]})").find("op 0 (explode): unknown operation") == 0);
  CHECK(replay_error(R"({"plushie":1,"ops":[{"op":"create"}]})") ==
        "op 0 (create): $.ops[0].stroke: missing (a list of [x, y] points)");
  CHECK(replay_error(R"({"plushie":1,"ops":[{"op":"create","stroke":[[0,0],[1,"a"],[0,1]]}]})") ==
        "op 0 (create): $.ops[0].stroke[1]: coordinate 1 is not a number");
  CHECK(replay_error(R"({"plushie":1,"ops":[{"op":"create","stroke":[[0,0],[1e9,0],[0,1]]}]})")
            .find("$.ops[0].stroke[1]: coordinate 1000000000 cm is outside the limit") != std::string::npos);
  CHECK(replay_error(R"({"plushie":1,"ops":[{"op":"create","stroke":[[0,0],[1,0]]}]})") ==
        "op 0 (create): the stroke has fewer than three points");
  CHECK(replay_error(R"({"plushie":1,"ops":[{"op":"create",)" + std::string(kTriangle) + R"(,"size":3}]})")
            .find("$.ops[0].size: unknown field") != std::string::npos);
  CHECK(replay_error(R"({"plushie":1,"ops":[{"op":"create",)" + std::string(kTriangle) +
                     R"(,"view":{"yaw":"left"}}]})") == "op 0 (create): $.ops[0].view.yaw: not a number");
}

TEST_CASE("names from the file are shown escaped and cut short, numbers in full, version 1.0 is 1") {
  // A control character in a name cannot break the message's line or drive the terminal.
  const std::string ctrl = replay_error(R"({"plushie":1,"ops":[{"op":"cre\u0000a\u001b[2J\nte"}]})");
  CHECK(ctrl == R"(op 0 (cre\u0000a\u001b[2J\u000ate): unknown operation "cre\u0000a\u001b[2J\u000ate" (known: create, cut, part, pull, pattern-pull))");
  CHECK(ctrl.find('\n') == std::string::npos);
  CHECK(error_of(R"({"plushie":1,"ops":[],"a\tb":1})").find(R"($.a\u0009b: unknown field)") == 0);
  // A 10,000-character name is cut to 40 bytes, at a character: "é" is two bytes.
  const std::string longname = replay_error(R"({"plushie":1,"ops":[{"op":")" + std::string(39, 'x') + "\u00e9\u00e9" +
                                            std::string(10000, 'y') + R"("}]})");
  CHECK(longname.find("op 0 (" + std::string(39, 'x') + "...)") == 0);
  CHECK(longname.size() < 200);
  // A cut between two characters keeps the whole one before it.
  const std::string whole = replay_error(R"({"plushie":1,"ops":[{"op":")" + std::string(38, 'x') + "\u00e9" +
                                         std::string(100, 'y') + R"("}]})");
  CHECK(whole.find("op 0 (" + std::string(38, 'x') + "\xc3\xa9...)") == 0);
  CHECK(replay_error(R"({"plushie":1,"ops":[{"op":"create","stroke":[[0,0],[10000.0001,0],[0,1]]}]})")
            .find("coordinate 10000.0001 cm is outside the limit of +-10000 cm") != std::string::npos);
  CHECK(error_of(R"({"plushie": 1.0, "ops": []})").find("$.ops: empty") == 0);  // read past the version
  CHECK(error_of(R"({"plushie": 1.5, "ops": []})").find("unsupported format version 1.5") != std::string::npos);
}

TEST_CASE("every op of a design is read before the first runs: a mistake in a later op fails at once") {
  // The create would fit for a while and log its steps; the unknown second op stops the replay first.
  int logged = 0;
  RunOptions options;
  options.log = [&](const std::string&) { ++logged; };
  std::string error;
  try {
    replay_design(parse_design(R"({"plushie":1,"ops":[{"op":"create",)" + std::string(kTriangle) +
                               R"(},{"op":"bogus-op","stroke":[[0,-5],[0,5]]}]})"),
                  ops::default_registry(), options);
  } catch (const InputError& e) {
    error = e.what();
  }
  CHECK(error.find("op 1 (bogus-op): unknown operation") == 0);
  CHECK(logged == 0);
  // A bad field in a later op, too.
  CHECK(replay_error(R"({"plushie":1,"ops":[{"op":"create",)" + std::string(kTriangle) + R"(},{"op":"create"}]})") ==
        "op 1 (create): $.ops[1].stroke: missing (a list of [x, y] points)");
}

TEST_CASE("an edge length that would need millions of vertices is refused before meshing") {
  const std::string err = replay_error(R"({"plushie":1,"edge_length":0.001,"ops":[{"op":"create",)" +
                                       std::string(R"("stroke":[[0,0],[100,0],[100,100],[0,100]])") + "}]}");
  CHECK(err.find("more than the limit") != std::string::npos);
}
