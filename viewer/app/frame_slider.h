// The frame slider of a sequence: the range, with the frames that are not on disk marked red
// under the groove and the frames decoded ahead (FrameCache) marked green, so a gap is seen
// before playback reaches it.
#pragma once

#include <QSlider>

#include <vector>

namespace cryptomatte::viewer {

class FrameSlider : public QSlider {
    Q_OBJECT

public:
    explicit FrameSlider(QWidget* parent = nullptr);

    // Per frame index, from the slider's minimum.
    void set_missing(std::vector<bool> missing);
    void set_cached(std::vector<bool> cached);
    const std::vector<bool>& missing() const noexcept { return missing_; }
    const std::vector<bool>& cached() const noexcept { return cached_; }

protected:
    void paintEvent(QPaintEvent* event) override;

private:
    std::vector<bool> missing_;
    std::vector<bool> cached_;
};

}  // namespace cryptomatte::viewer
