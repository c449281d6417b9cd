// The explorer's small widgets (the central model view is mesh_view.hpp): an arrow with its two thumbnails,
// the interpolation polygon and the parametric positioning frame. They paint and forward input; the
// barycentric weights and latent state come from the logic classes.
#pragma once
#include <QImage>
#include <QLabel>
#include <QToolButton>
#include <QWidget>

#include "procspace/explorer/mesh_view.hpp"
#include "procspace/explorer/render_worker.hpp"
#include "procspace/models/barycentric.hpp"
#include "procspace/train/latent_navigator.hpp"

namespace procspace::explorer {

// Colours of the latent axes (Figure 2): red, green, blue.
QColor axisColor(int axis);

// One arrow (a latent axis and direction) with the "next" and "last" model thumbnails beside it.
class ArrowTile : public QWidget {
  Q_OBJECT
 public:
  ArrowTile(train::Move move, const QString& shortcutText, QWidget* parent = nullptr);
  train::Move move() const { return move_; }
  void setNext(const QImage& image);
  void setLast(const QImage& image);
  void setAtEdge(bool atEdge);
  static constexpr int kThumbSize = 96;

 signals:
  void pressed(procspace::train::Move move);

 private:
  train::Move move_;
  QToolButton* button_;
  QLabel* next_;
  QLabel* last_;
};

// Saved models at the corners of a regular polygon; dragging the handle inside emits the generalized
// barycentric weights of its position (Yumer et al. 2015, Figure 3).
class InterpolationPane : public QWidget {
  Q_OBJECT
 public:
  explicit InterpolationPane(QWidget* parent = nullptr);
  void setModels(const QStringList& names, const QList<QImage>& thumbnails);
  void setKind(BarycentricKind kind) { kind_ = kind; }
  // Moves the handle to polygon coordinates (clamped), emitting weights as a drag would.
  void dragTo(const Eigen::Vector2d& position);
  int modelCount() const { return int(names_.size()); }
  QSize sizeHint() const override { return {320, 300}; }

 signals:
  void dragStarted();
  void weightsChanged(const std::vector<double>& weights);

 protected:
  void paintEvent(QPaintEvent*) override;
  void mousePressEvent(QMouseEvent*) override;
  void mouseMoveEvent(QMouseEvent*) override;

 private:
  QPointF toWidget(const Eigen::Vector2d& p) const;
  Eigen::Vector2d fromWidget(const QPointF& p) const;
  QStringList names_;
  QList<QImage> thumbnails_;
  Polygon polygon_;
  Eigen::Vector2d handle_ = Eigen::Vector2d::Zero();
  BarycentricKind kind_ = BarycentricKind::kMeanValue;
};

// The latent box as a rotatable 3D frame with RGB axes and the current point (a painter projection).
class PositioningPane : public QWidget {
  Q_OBJECT
 public:
  explicit PositioningPane(QWidget* parent = nullptr);
  void setBox(const train::LatentBox& box);
  void setPoint(const Eigen::VectorXf& z);
  QSize sizeHint() const override { return {300, 260}; }

 protected:
  void paintEvent(QPaintEvent*) override;
  void mousePressEvent(QMouseEvent*) override;
  void mouseMoveEvent(QMouseEvent*) override;

 private:
  QPointF project(const Eigen::Vector3d& unitCube) const;
  train::LatentBox box_;
  Eigen::VectorXf point_;
  double yaw_ = -35.0;
  double pitch_ = 20.0;
  QPoint last_;
};

}  // namespace procspace::explorer
