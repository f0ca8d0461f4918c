from glob import glob

from setuptools import find_packages, setup

package_name = 'emobot_ivs'

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
        ('share/' + package_name + '/config', glob('config/*')),
    ],
    install_requires=['setuptools'],
    zip_safe=False,
    maintainer='EMOBOT developers',
    maintainer_email='emobot@example.org',
    description='The EMOBOT internal value system: drives and emotions.',
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'ivs_node = emobot_ivs.node:main',
            'ivs_replay = emobot_ivs.replay:main',
            'ivs_scenario = emobot_ivs.scenario:main',
            'ivs_plot = emobot_ivs.plot:main',
        ],
    },
)
