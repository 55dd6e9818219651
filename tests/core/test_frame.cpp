#include <crease/frame.hpp>
#include <gtest/gtest.h>

using namespace crease;

TEST(Frame, TypedSlots) {
  Frame f;
  f.put("a.plane", Plane{});
  EXPECT_TRUE(f.has("a.plane"));
  EXPECT_EQ(*f.type_of("a.plane"), PortType::plane);
  EXPECT_NO_THROW(f.get<Plane>("a.plane"));
  try {
    f.get<Cloud>("a.plane");
    FAIL();
  } catch (const StageError& e) {
    EXPECT_STREQ(e.what(), "frame slot 'a.plane' holds a plane, not a cloud");
  }
  EXPECT_THROW(f.get<Plane>("missing"), StageError);
}

TEST(Frame, ContextChecksDeclaredPortsAndTypes) {
  Frame f;
  f.put("src.cloud", Cloud{});
  StageBinding b;
  b.stage_id = "s";
  b.plugin = "p";
  b.inputs["cloud"] = {"src.cloud", PortType::cloud};
  b.inputs["plane"] = {"", PortType::plane};
  b.outputs["out"] = {"s.out", PortType::scalar};
  StageContext ctx(f, b, "");
  EXPECT_NO_THROW(ctx.input<Cloud>("cloud"));
  EXPECT_EQ(ctx.optional_input<Plane>("plane"), nullptr);
  EXPECT_THROW(ctx.input<Plane>("plane"), StageError);   // not connected
  EXPECT_THROW(ctx.input<Plane>("cloud"), StageError);   // wrong type
  EXPECT_THROW(ctx.input<Cloud>("other"), StageError);   // undeclared
  EXPECT_THROW(ctx.output("out", Plane{}), StageError);  // wrong type
  ctx.output("out", Scalar{2.0, "m"});
  EXPECT_DOUBLE_EQ(f.get<Scalar>("s.out").value, 2.0);
  EXPECT_FALSE(ctx.debug());
  ctx.end_frame("no_bin", "why");
  EXPECT_TRUE(f.ended);
  EXPECT_EQ(f.ended_by, "s");
}
